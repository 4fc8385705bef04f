#pragma once
// Internal: post-passes of SpaceSweep (space_sweep.h) on the kernel's winners. Not for callers.
//
// Sub-plane refinement: the parabola through the aggregated costs of three whole planes locks the
// estimate to the planes when a plane step is several pixels of image motion (ground-parallel
// planes on a 1024 px NavCam: ~4.6 px at 3 m), and SGM's penalties flatten that parabola further.
// Instead the raw ZNCC of the window is re-evaluated at sub-plane positions around the aggregated
// winner: since every plane homography is H(k) = K_r (R + t n^T s_k) K_l^-1 with s_k linear in k,
// H(k) = H(0) + k (H(1) - H(0)) holds for fractional k too, so any sub-plane warp is exact.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <cstdint>

namespace rovernav::stereo::internal {

struct RefineParams {
  int window_size = 5;
  double step_px = 0.5;          // image motion (centre pixel) between the final samples; coarse ones 2x
  double min_zncc = 0.0;         // refined correlation below this: invalid (kNotUnique)
  bool reject_at_edge = true;    // raw optimum at +-1 plane from the winner: invalid (kNotUnique)
};

struct RefineCounts {
  int refined = 0, low_score = 0, at_edge = 0, outside = 0;
};

// left, right: CV_32F integer grey images (space_sweep.cpp's Prepare). plane: CV_32F sub-plane
// winners (NaN invalid), replaced by the refined index; reason (CV_8U internal::Reason) updated
// for the pixels made invalid.
RefineCounts RefineSubPlane(const cv::Mat& left, const cv::Mat& right, const Eigen::Matrix3d& H0,
                            const Eigen::Matrix3d& dH, int num_planes, const RefineParams& params, cv::Mat* plane,
                            cv::Mat* reason);

// Speckle removal (Hirschmueller's, as cv::filterSpeckles): 4-connected regions of valid pixels
// whose neighbours differ by at most max_diff_planes, smaller than max_size_px, are made invalid
// (reason kNotUnique). Returns the number of pixels removed.
int RemoveSpeckles(int max_size_px, double max_diff_planes, cv::Mat* plane, cv::Mat* reason);

// Hole filling: an invalid pixel that `fillable` allows (its ray meets the plane family) takes
// the winners found nearest along eight directions within max_px, when at least min_directions
// find one and they span at most max_spread_planes: the second-lowest for a pixel hidden in the
// right view (reason kOccluded: the background, lower on ground-parallel planes), else the median.
// Filled pixels become kValid.
struct FillParams {
  int max_px = 0;                   // 0: off
  int min_directions = 6;
  double max_spread_planes = 4.0;
};
struct FillCounts {
  int filled = 0, too_spread = 0;
};
FillCounts FillHoles(const FillParams& params, const cv::Mat& fillable, cv::Mat* plane, cv::Mat* reason);

// Median filter of the valid winners, window_px (3 or 5) square, `passes` times: an invalid pixel
// enters the window as its row's nearest valid winner (OpenCV's median has no missing values) and
// stays invalid. Removes the isolated wrong winners aggregation leaves behind (Hirschmueller 2008,
// section 4: post-filtering of the disparity image). Returns the pixels whose winner changed.
int MedianFilterPlanes(int window_px, int passes, cv::Mat* plane);

}  // namespace rovernav::stereo::internal
