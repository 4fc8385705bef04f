#pragma once
// SHA-256 (FIPS 180-4, OpenSSL's libcrypto) of a byte buffer, as lowercase hex. Used to
// fingerprint downlinked images and orbital rasters so that re-ingesting the same data is
// recognised.
#include <cstdint>
#include <span>
#include <string>

namespace rovernav {

std::string Sha256Hex(std::span<const std::uint8_t> bytes);
std::string Sha256HexOfFile(const std::string& path);

}  // namespace rovernav
