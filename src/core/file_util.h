#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rovernav {

// Whole file as bytes; InputError naming the path when it cannot be read.
std::vector<std::uint8_t> ReadFileBytes(const std::filesystem::path& path);
std::string ReadFileText(const std::filesystem::path& path);
// Writes through a temporary file and a rename, so a reader never sees a half-written file.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);
// `text` in single quotes for sh, its own single quotes escaped ('\'').
std::string ShellQuoted(const std::string& text);
// The current time as ISO 8601 UTC to the second, "2026-12-25T05:55:29Z" (as the store's columns).
std::string UtcNowIso8601();

}  // namespace rovernav
