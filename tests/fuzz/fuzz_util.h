#pragma once
// Shared by the libFuzzer targets: a scratch folder for parsers that read files, and the check that
// a refusal is the promised kind of error (one that names the file), not a crash or a stray
// exception type.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace rovernav::fuzz {

// This process's scratch folder under TMPDIR (scripts/fuzz points TMPDIR at the build tree).
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "rovernav-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) {
      std::perror("mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(ScratchDir(), ignored);
    });
    return std::filesystem::path(pattern);
  }();
  return dir;
}

inline void WriteFile(const std::filesystem::path& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();
}

inline void WriteFile(const std::filesystem::path& path, const std::string& text) {
  WriteFile(path, text.data(), text.size());
}

// A refusal must name what it refused: the CLI prints what() as the one line the user gets.
[[noreturn]] inline void Finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "FINDING: %s: %s\n", what, detail.c_str());
  std::abort();
}

inline void CheckNamesSource(const Error& e, const std::string& source) {
  const std::string message = e.what();
  if (message.find(source) == std::string::npos) Finding("refusal does not name the source", message);
}

// Runs `parse`; an InputError (or StoreError for the store's codec) naming `source` is a refusal,
// any other exception escaping the parser is a finding.
template <typename Parse>
void ExpectParsesOrRefuses(const std::string& source, Parse&& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    CheckNamesSource(e, source);
  } catch (const StoreError& e) {
    CheckNamesSource(e, source);
  } catch (const std::exception& e) {
    Finding("exception other than InputError/StoreError", e.what());
  }
}

}  // namespace rovernav::fuzz
