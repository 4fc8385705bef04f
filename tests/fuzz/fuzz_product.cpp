// Mission image products (io/pds_product.h). The input's first byte picks the kind (modulo 3): 0,
// an image file with an attached label (PDS3 or VICAR: the reader tells them apart), read as
// ingest reads it and then decoded as the stages decode a stored frame; 1, a raw-image
// `-metadata.json` with a valid 4 x 3 PNG beside it; 2, a PDS4 label with a 64 KiB data file
// FUZZ.IMG beside it.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fuzz/fuzz_util.h"
#include "io/pds_product.h"


extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovernav;
  if (size < 1) return 0;
  const std::filesystem::path& dir = fuzz::ScratchDir();
  if (data[0] % 3 == 2) {
    static const bool data_written = [&] {
      std::vector<std::uint8_t> bytes(64u << 10);
      for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 31 + 7);
      fuzz::WriteFile(dir / "FUZZ.IMG", bytes.data(), bytes.size());
      return true;
    }();
    (void)data_written;
    const std::filesystem::path path = dir / "FUZZ.xml";
    fuzz::WriteFile(path, data + 1, size - 1);
    fuzz::ExpectParsesOrRefuses(path.string(), [&] {
      std::vector<std::uint8_t> bytes;
      const io::MissionProduct product = io::ReadMissionProduct(path, &bytes);
      if (!product.layout) fuzz::Finding("PDS4 product without a layout", path.string());
      if (product.kind != io::ProductKind::kPds4) fuzz::Finding("a .xml read as another kind", path.string());
      const cv::Mat pixels = io::ReadProductPixels(bytes, *product.layout, path.string());
      if (pixels.cols != product.width || pixels.rows != product.height) {
        fuzz::Finding("pixels differ from the labelled size", std::to_string(pixels.cols));
      }
    });
  } else if (data[0] % 3 == 0) {
    const std::filesystem::path path = dir / "FUZZ.IMG";
    fuzz::WriteFile(path, data + 1, size - 1);
    fuzz::ExpectParsesOrRefuses(path.string(), [&] {
      std::vector<std::uint8_t> bytes;
      const io::MissionProduct product = io::ReadMissionProduct(path, &bytes);
      if (!product.layout) fuzz::Finding("binary product without a layout", path.string());
      const cv::Mat pixels = io::ReadProductPixels(bytes, *product.layout, path.string());
      if (pixels.cols != product.width || pixels.rows != product.height) {
        fuzz::Finding("pixels differ from the labelled size", std::to_string(pixels.cols));
      }
      const cv::Mat decoded = io::DecodeLabelledImage(bytes, path.string());
      if (decoded.size() != pixels.size()) fuzz::Finding("decoded image differs from the product's pixels", "");
    });
  } else {
    static const bool png_written = cv::imwrite((dir / "FUZZ.png").string(), cv::Mat(3, 4, CV_8U, cv::Scalar(90)));
    if (!png_written) std::abort();
    const std::filesystem::path path = dir / "FUZZ-metadata.json";
    fuzz::WriteFile(path, data + 1, size - 1);
    fuzz::ExpectParsesOrRefuses(path.string(), [&] {
      const io::MissionProduct product = io::ReadMissionProduct(path);
      if (product.width != 4 || product.height != 3) fuzz::Finding("raw image size", std::to_string(product.width));
    });
  }
  return 0;
}
