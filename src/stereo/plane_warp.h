#pragma once
// Internal: the sweep's resampling of the right image through a plane homography (sweep_kernel.cpp).
// Not for callers.
//
// The output is cv::warpPerspective(src, dst, M, size, INTER_LINEAR | WARP_INVERSE_MAP,
// BORDER_REPLICATE) bit for bit (OpenCV 4's arithmetic: per pixel the source position in double
// from the origin of its 64-pixel block, rounded to 1/32 pixel, and the bilinear weights of those
// 1/32 steps in 15-bit fixed point), without OpenCV's per-pixel branch for samples near or beyond
// the border: the source is padded once by replication, so that every sample reads two byte pairs.
#include <opencv2/core.hpp>

#include <cstdint>

namespace rovernav::stereo::internal {

class PlaneWarper {
 public:
  explicit PlaneWarper(const cv::Mat& src);  // CV_8UC1, at most 32767 pixels wide and high

  // dst (CV_8UC1, reallocated to size) gets src at M * (x, y, 1) for every dst pixel (x, y).
  void Warp(const cv::Matx33d& M, cv::Size size, cv::Mat* dst) const;

  // Tests: false samples with the scalar code a CPU without AVX2 runs (the same bytes).
  static void UseSimdForTesting(bool use);

 private:
  cv::Mat padded_;  // src with one replicated row and column before, one row and three columns after
  int width_ = 0, height_ = 0;
};

}  // namespace rovernav::stereo::internal
