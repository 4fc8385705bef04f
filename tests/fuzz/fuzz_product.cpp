// Mission image products (io/pds_product.h). The input's first byte picks the kind: even, an image
// file with an attached label (PDS3 or VICAR: the reader tells them apart), read as ingest reads it
// and then decoded as the stages decode a stored frame; odd, a raw-image `-metadata.json` with a
// valid 4 x 3 PNG beside it.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fuzz/fuzz_util.h"
#include "io/pds_product.h"


extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovernav;
  if (size < 1) return 0;
  const std::filesystem::path& dir = fuzz::ScratchDir();
  if ((data[0] & 1) == 0) {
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
