#pragma once
// Internal: the row-streaming sweep kernel behind SpaceSweep (space_sweep.h). Not for callers.
//
// Rows stream top to bottom. For each row entering the window, every (pixel, plane) sample of the
// right image warped through the plane homography is formed, its window sums are kept with running
// sums over a ring of rows (O(1) per pixel and plane, exact: integer grey levels keep every float
// sum below 2^24), the row's cost is aggregated along five SGM paths and reduced by winner-take-all.
// With eight paths the rows' costs and sums are kept, and a bottom-up pass adds the other three
// paths before winner-take-all.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace rovernav::stereo::internal {

struct KernelParams {
  int window_size = 5;
  bool zncc = true;          // else SAD
  int max_cost = 1024;       // truncation, cost units
  bool aggregate = true;
  int paths = 5;             // 5: one top-down pass; 8: and a bottom-up pass over the held volume
  int p1 = 64, p2 = 1024;
  double uniqueness_ratio = 0.05;
  double min_texture_std = 2.0;
  bool fill_unobserved = false;
};

enum Reason : std::uint8_t { kValid = 0, kNoTexture = 1, kNotUnique = 2, kUnobserved = 3, kOccluded = 4 };

struct KernelOutput {
  cv::Mat plane;       // CV_32F sub-plane index of the winner, NaN where invalid
  cv::Mat confidence;  // CV_32F
  cv::Mat reason;      // CV_8U Reason
  bool fast_path = false;
};

// left, right: CV_32F grey images holding integers in [-128, 127], same size. H[k] maps a left
// pixel (x, y, 1) to the right image for plane k. When every H[k] is the shift x -> x + s0 - k
// the warp needs no resampling (rectified pairs, planes at whole disparities).
KernelOutput RunSweepKernel(const cv::Mat& left, const cv::Mat& right,
                            const std::vector<Eigen::Matrix3d>& H, const KernelParams& params);

}  // namespace rovernav::stereo::internal
