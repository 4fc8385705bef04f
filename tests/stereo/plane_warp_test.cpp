// The sweep's plane warp against the OpenCV call it replaces, byte for byte.
#include "stereo/plane_warp.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace rovernav::stereo::internal {
namespace {

// Strips as the sweep warps them (16 or 32 rows, shorter at the bottom, full width) and odd
// sizes, through homographies that move parts of the strip far outside the source (the
// replicated border) or shrink and enlarge it.
void ExpectSameBytesAsWarpPerspective() {
  cv::RNG rng(29);
  for (const cv::Size source_size : {cv::Size(300, 200), cv::Size(7, 5), cv::Size(1, 1)}) {
    cv::Mat source(source_size, CV_8UC1);
    rng.fill(source, cv::RNG::UNIFORM, 0, 256);
    const PlaneWarper warper(source);
    const double w = source_size.width, h = source_size.height;
    for (int trial = 0; trial < 300; ++trial) {
      const int rows = trial % 3 == 0 ? 16 : trial % 3 == 1 ? 32 : rng.uniform(1, 40);
      const int cols = trial % 2 == 0 ? 300 : rng.uniform(1, 700);
      const cv::Matx33d M(rng.uniform(0.5, 1.5), rng.uniform(-0.3, 0.3), rng.uniform(-w, w),
                          rng.uniform(-0.3, 0.3), rng.uniform(0.5, 1.5), rng.uniform(-h, 2 * h),
                          rng.uniform(-2e-3, 2e-3), rng.uniform(-2e-3, 2e-3), rng.uniform(0.5, 1.5));
      cv::Mat expected, actual;
      cv::warpPerspective(source, expected, M, cv::Size(cols, rows), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                          cv::BORDER_REPLICATE);
      warper.Warp(M, cv::Size(cols, rows), &actual);
      ASSERT_EQ(actual.size(), expected.size());
      ASSERT_EQ(actual.type(), CV_8UC1);
      ASSERT_EQ(cv::countNonZero(actual != expected), 0)
          << "source " << source_size << ", trial " << trial << ", M " << M;
    }
  }
}

TEST(PlaneWarp, SameBytesAsWarpPerspectiveInsideAndBeyondTheBorder) { ExpectSameBytesAsWarpPerspective(); }

// The scalar sampling of CPUs without AVX2 (with it, it runs only for each block's last pixels).
TEST(PlaneWarp, SameBytesWithoutAvx2) {
  PlaneWarper::UseSimdForTesting(false);
  ExpectSameBytesAsWarpPerspective();
  PlaneWarper::UseSimdForTesting(true);
}

}  // namespace
}  // namespace rovernav::stereo::internal
