// The store's array blob codec (store/blob.h): decoding arbitrary bytes either refuses with a
// StoreError naming the column or gives an array whose shape accounts for every data byte, and
// re-encoding it gives the input back (bytes 6-7 aside, which the decoder does not read).
#include <cstring>

#include "fuzz/fuzz_util.h"
#include "store/blob.h"

namespace {

using namespace rovernav;

template <typename T>
void DecodeAs(std::span<const std::uint8_t> bytes) {
  fuzz::ExpectParsesOrRefuses("blob.column", [&] {
    std::vector<std::uint32_t> shape;
    const std::vector<T> values = store::DecodeArray<T>(bytes, "blob.column", &shape);
    std::size_t count = 1;
    for (std::uint32_t extent : shape) count *= extent;
    if (count != values.size()) fuzz::Finding("decoded shape and element count disagree", std::to_string(count));
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  fuzz::ExpectParsesOrRefuses("blob.column", [&] {
    const store::ArrayBlob array = store::DecodeBlob(bytes, "blob.column");
    std::vector<std::uint8_t> again = store::EncodeBlob(array);
    if (again.size() != size) fuzz::Finding("re-encoded size differs", std::to_string(again.size()));
    again[6] = data[6];
    again[7] = data[7];
    if (std::memcmp(again.data(), data, size) != 0) fuzz::Finding("re-encoded bytes differ", "");
  });
  DecodeAs<std::uint8_t>(bytes);
  DecodeAs<std::uint16_t>(bytes);
  DecodeAs<std::int32_t>(bytes);
  DecodeAs<float>(bytes);
  DecodeAs<double>(bytes);
  DecodeAs<std::int64_t>(bytes);
  return 0;
}
