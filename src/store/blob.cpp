#include "store/blob.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "core/error.h"

namespace rovernav::store {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the blob codec writes little-endian by copying; add byte swapping for big-endian hosts");

constexpr std::uint8_t kMagic[4] = {'R', 'N', 'A', '1'};
constexpr std::size_t kHeaderBytes = 8;

void AppendU32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

std::uint32_t ReadU32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
         (std::uint32_t{p[3]} << 24);
}

std::size_t ElementCount(const std::vector<std::uint32_t>& shape) {
  std::size_t count = 1;
  for (std::uint32_t extent : shape) count *= extent;
  return count;
}

}  // namespace

std::size_t DTypeSize(DType dtype) {
  switch (dtype) {
    case DType::kU8: return 1;
    case DType::kU16: return 2;
    case DType::kI32: return 4;
    case DType::kF32: return 4;
    case DType::kF64: return 8;
    case DType::kI64: return 8;
  }
  return 0;
}

std::vector<std::uint8_t> EncodeBlob(const ArrayBlob& array) {
  if (array.shape.empty() || array.shape.size() > 4) throw StoreError("array blob: 1 to 4 dimensions expected");
  if (ElementCount(array.shape) * DTypeSize(array.dtype) != array.data.size()) {
    throw StoreError("array blob: data size does not match the shape");
  }
  std::vector<std::uint8_t> out(kMagic, kMagic + 4);
  out.push_back(static_cast<std::uint8_t>(array.dtype));
  out.push_back(static_cast<std::uint8_t>(array.shape.size()));
  out.push_back(0);
  out.push_back(0);
  for (std::uint32_t extent : array.shape) AppendU32(out, extent);
  out.insert(out.end(), array.data.begin(), array.data.end());
  return out;
}

ArrayBlob DecodeBlob(std::span<const std::uint8_t> bytes, const std::string& what) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 4) != 0) {
    throw StoreError(what + ": not an array blob (bad magic or too short)");
  }
  ArrayBlob array;
  const std::uint8_t dtype = bytes[4];
  if (dtype < 1 || dtype > 6) throw StoreError(what + ": unknown dtype code " + std::to_string(dtype));
  array.dtype = static_cast<DType>(dtype);
  const std::size_t ndim = bytes[5];
  if (ndim < 1 || ndim > 4) throw StoreError(what + ": bad number of dimensions " + std::to_string(ndim));
  const std::size_t data_offset = kHeaderBytes + 4 * ndim;
  if (bytes.size() < data_offset) throw StoreError(what + ": truncated header");
  for (std::size_t i = 0; i < ndim; ++i) array.shape.push_back(ReadU32(bytes.data() + kHeaderBytes + 4 * i));
  // The bytes the shape implies, computed so that extents whose product wraps past 2^64 (four of
  // 65536 wrap to 0) cannot match a short blob: a product growing past the blob's size is refused.
  std::size_t expected = 0;
  if (std::find(array.shape.begin(), array.shape.end(), 0u) == array.shape.end()) {
    expected = DTypeSize(array.dtype);
    for (std::uint32_t extent : array.shape) {
      if (expected > bytes.size() / extent) {
        throw StoreError(what + ": shape needs more data bytes than the blob's " + std::to_string(bytes.size()));
      }
      expected *= extent;
    }
  }
  if (bytes.size() - data_offset != expected) {
    throw StoreError(what + ": " + std::to_string(bytes.size() - data_offset) + " data bytes, shape needs " +
                     std::to_string(expected));
  }
  array.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(data_offset), bytes.end());
  return array;
}

template <typename T>
std::vector<std::uint8_t> EncodeArray(std::span<const T> values, std::vector<std::uint32_t> shape) {
  ArrayBlob array;
  array.dtype = DTypeOf<T>();
  array.shape = std::move(shape);
  array.data.resize(values.size_bytes());
  if (!values.empty()) std::memcpy(array.data.data(), values.data(), values.size_bytes());
  return EncodeBlob(array);
}

template <typename T>
std::vector<T> DecodeArray(std::span<const std::uint8_t> bytes, const std::string& what,
                           std::vector<std::uint32_t>* shape_out) {
  ArrayBlob array = DecodeBlob(bytes, what);
  if (array.dtype != DTypeOf<T>()) {
    throw StoreError(what + ": dtype code " + std::to_string(static_cast<int>(array.dtype)) + ", expected " +
                     std::to_string(static_cast<int>(DTypeOf<T>())));
  }
  std::vector<T> values(array.data.size() / sizeof(T));
  if (!values.empty()) std::memcpy(values.data(), array.data.data(), array.data.size());
  if (shape_out) *shape_out = array.shape;
  return values;
}

#define ROVERNAV_INSTANTIATE_BLOB(T)                                                              \
  template std::vector<std::uint8_t> EncodeArray<T>(std::span<const T>, std::vector<std::uint32_t>); \
  template std::vector<T> DecodeArray<T>(std::span<const std::uint8_t>, const std::string&,       \
                                         std::vector<std::uint32_t>*);
ROVERNAV_INSTANTIATE_BLOB(std::uint8_t)
ROVERNAV_INSTANTIATE_BLOB(std::uint16_t)
ROVERNAV_INSTANTIATE_BLOB(std::int32_t)
ROVERNAV_INSTANTIATE_BLOB(float)
ROVERNAV_INSTANTIATE_BLOB(double)
ROVERNAV_INSTANTIATE_BLOB(std::int64_t)
#undef ROVERNAV_INSTANTIATE_BLOB

}  // namespace rovernav::store
