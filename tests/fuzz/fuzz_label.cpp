// The label parsers of mission products: the input's first byte picks PDS3's ODL (0 modulo 3),
// VICAR (1) or a PDS4 XML label (2), the rest is the label.
#include "fuzz/fuzz_util.h"
#include "io/pds4_label.h"
#include "io/pds_label.h"
#include "io/vicar_label.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovernav;
  if (size < 1) return 0;
  const std::span<const std::uint8_t> label(data + 1, size - 1);
  if (data[0] % 3 == 2) {
    fuzz::ExpectParsesOrRefuses("fuzz.xml", [&] {
      const bool looks = io::LooksLikePds4Label(label);
      const io::Pds4Label pds4 = io::ParsePds4Label({reinterpret_cast<const char*>(label.data()), label.size()}, "fuzz.xml");
      // A label that parses has a Product_Observational root, which the sniffer must see too.
      if (!looks) fuzz::Finding("PDS4 label parsed but not recognised as one", pds4.logical_identifier);
      // Each of the nine components is read once, whatever the label repeats.
      if (pds4.model && pds4.model->components.size() > 9) {
        fuzz::Finding("more than 9 camera model components", std::to_string(pds4.model->components.size()));
      }
    });
  } else if (data[0] % 3 == 0) {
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
