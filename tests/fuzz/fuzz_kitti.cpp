// A KITTI odometry sequence (io/kitti_sequence.h) in a scratch folder with one 4 x 3 stereo pair:
// the input's first byte picks calib.txt (even; no poses.txt) or poses.txt (odd; with a valid
// calib.txt), the rest is the file.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fuzz/fuzz_util.h"
#include "io/kitti_sequence.h"

namespace {

// KITTI 00's P0 and P1 (the seed corpus has the same).
constexpr char kCalib[] =
    "P0: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 0.000000000000e+00 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 0.000000000000e+00\n"
    "P1: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 -3.861448000000e+02 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 0.000000000000e+00\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovernav;
  if (size < 1) return 0;
  const std::filesystem::path& dir = fuzz::ScratchDir();
  static const bool images_written = [&] {
    std::filesystem::create_directories(dir / "image_0");
    std::filesystem::create_directories(dir / "image_1");
    const cv::Mat image(3, 4, CV_8U, cv::Scalar(90));
    return cv::imwrite((dir / "image_0" / "000000.png").string(), image) &&
           cv::imwrite((dir / "image_1" / "000000.png").string(), image);
  }();
  if (!images_written) std::abort();
  const bool poses = (data[0] & 1) != 0;
  std::filesystem::remove(dir / "poses.txt");
  if (poses) {
    fuzz::WriteFile(dir / "calib.txt", kCalib);
    fuzz::WriteFile(dir / "poses.txt", data + 1, size - 1);
  } else {
    fuzz::WriteFile(dir / "calib.txt", data + 1, size - 1);
  }
  const std::filesystem::path named = dir / (poses ? "poses.txt" : "calib.txt");
  fuzz::ExpectParsesOrRefuses(named.string(), [&] {
    const io::KittiSequence sequence = io::LoadKittiSequence(dir.string());
    if (sequence.left_paths.size() != 1) fuzz::Finding("frames of a one-pair sequence", std::to_string(sequence.left_paths.size()));
    if (sequence.T_first_left_truth.size() > 1) fuzz::Finding("more poses than frames", "");
    for (const Rigid3d& T : sequence.T_first_left_truth) {
      if (!T.matrix().allFinite()) fuzz::Finding("a pose accepted with a non-finite value", "");
    }
  });
  return 0;
}
