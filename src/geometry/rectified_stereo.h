#pragma once
// Rectified stereo: the one test of a row-aligned rig, and the one conversion between disparity
// and a point (001 section 2.2's dense points, 002 section 4.1.3 Eq. 2's ROI centroids).
#include <Eigen/Core>
#include <optional>

#include "geometry/stereo_rig.h"

namespace rovernav {

// True when the rig's images are row-aligned as they are: no distortion, equal focal lengths, cy
// and sizes, the right camera displaced along the left camera's +x axis without rotation (within
// 1e-9). The principal points' columns may differ (cx_left - cx_right is a disparity offset).
bool IsRectified(const StereoRig& rig);

// A row-aligned pinhole pair (a rectified rig, or the output of a rectification): a point at depth
// Z has disparity u_left - u_right = fx B / Z + (cx_left - cx_right).
struct RectifiedStereo {
  double fx = 0, fy = 0, cx_left = 0, cx_right = 0, cy = 0, baseline_m = 0;

  // The pair of a rig that IsRectified().
  static RectifiedStereo Of(const StereoRig& rig);
  // The left-camera point of left pixel (u, v) at disparity_px; nullopt unless the disparity less
  // the principal-point offset is positive.
  std::optional<Eigen::Vector3d> PointOfDisparity(double u, double v, double disparity_px) const;
  double DisparityOfDepth(double depth_m) const { return fx * baseline_m / depth_m + (cx_left - cx_right); }
};

}  // namespace rovernav
