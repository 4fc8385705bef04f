// Middlebury v3 files (stereo/middlebury.h): the input's first byte picks calib.txt (even) or a
// PFM disparity map (odd), the rest is the file.
#include <opencv2/core.hpp>

#include "fuzz/fuzz_util.h"
#include "stereo/middlebury.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovernav;
  if (size < 1) return 0;
  if ((data[0] & 1) == 0) {
    const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
    fuzz::ExpectParsesOrRefuses("scene/calib.txt", [&] {
      const stereo::MiddleburyCalib calib = stereo::ParseMiddleburyCalib(text, "scene/calib.txt");
      if (calib.width <= 0 || calib.height <= 0 || calib.ndisp <= 0) fuzz::Finding("calib accepted with a bad size", "");
      (void)stereo::MiddleburyRig(calib);
    });
  } else {
    const std::filesystem::path path = fuzz::ScratchDir() / "disp0GT.pfm";
    fuzz::WriteFile(path, data + 1, size - 1);
    fuzz::ExpectParsesOrRefuses(path.string(), [&] {
      const cv::Mat disparity = stereo::ReadPfm(path);
      if (disparity.type() != CV_32F || disparity.empty()) fuzz::Finding("PFM accepted as an empty or non-float map", "");
    });
  }
  return 0;
}
