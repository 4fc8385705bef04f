// The label parsers of mission products: the input's first byte picks PDS3's ODL (even) or VICAR
// (odd), the rest is the label.
#include "fuzz/fuzz_util.h"
#include "io/pds_label.h"
#include "io/vicar_label.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovernav;
  if (size < 1) return 0;
  const std::span<const std::uint8_t> label(data + 1, size - 1);
  if ((data[0] & 1) == 0) {
    fuzz::ExpectParsesOrRefuses("fuzz.lbl", [&] {
      const io::OdlLabel odl =
          io::ParseOdl({reinterpret_cast<const char*>(label.data()), label.size()}, "fuzz.lbl");
      if (odl.end_offset_bytes > label.size()) fuzz::Finding("END past the text", std::to_string(odl.end_offset_bytes));
      // What pds_product.cpp asks of a parsed label.
      for (const auto& [keyword, value] : odl.root.keywords) {
        try {
          (void)value.Numbers(keyword);
        } catch (const InputError& e) {
          fuzz::CheckNamesSource(e, keyword);
        }
      }
    });
  } else {
    fuzz::ExpectParsesOrRefuses("fuzz.vic", [&] {
      (void)io::LooksLikeVicar(label);
      const io::VicarLabel vicar = io::ParseVicarLabel(label, "fuzz.vic");
      if (vicar.lines <= 0 || vicar.samples <= 0 || vicar.label_size_bytes <= 0) {
        fuzz::Finding("VICAR label accepted without a size", std::to_string(vicar.lines));
      }
    });
  }
  return 0;
}
