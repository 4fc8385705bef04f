#pragma once
// A ray-cast stereo pair of a textured flat ground (z = 0 in the site frame) with textured
// axis-aligned boxes standing on it, for the hazard tests and benchmark.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/stereo_rig.h"

namespace rovernav::hazard::testing {

struct SyntheticBox {
  Eigen::Vector2d center_xy_m;  // site frame
  Eigen::Vector2d size_xy_m;
  double height_m = 0;
};

// 512x384 pinhole pair (fx = 450), baseline_m apart, mounted 1 m above the ground looking forward
// along body x, pitched down by pitch_deg.
StereoRig MakeRig(double baseline_m = 0.12, double pitch_deg = 15, int width = 512, int height = 384);

// Renders both views (CV_8UC3, 2x2 supersampled) at the rover pose T_site_body.
void RenderPair(const StereoRig& rig, const Rigid3d& T_site_body, const std::vector<SyntheticBox>& boxes,
                cv::Mat* left, cv::Mat* right);

// The left view's z along the optical axis at each pixel centre (0 = sky), as the simulator's
// truth depth maps.
cv::Mat DepthMap(const PinholeIntrinsics& k, const Rigid3d& T_site_camera, const std::vector<SyntheticBox>& boxes);

}  // namespace rovernav::hazard::testing
