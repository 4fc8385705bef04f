#include "geometry/rectified_stereo.h"

#include <Eigen/Geometry>
#include <cmath>

namespace rovernav {

bool IsRectified(const StereoRig& rig) {
  const PinholeIntrinsics &l = rig.left, &r = rig.right;
  for (int i = 0; i < 5; ++i) {
    if (l.distortion[i] != 0 || r.distortion[i] != 0) return false;
  }
  if (l.fx != r.fx || l.fy != r.fy || l.cy != r.cy || l.width != r.width || l.height != r.height) return false;
  const Eigen::Vector3d t = rig.T_right_left.translation();
  const double angle = Eigen::AngleAxisd(rig.T_right_left.rotation()).angle();
  return angle < 1e-9 && t.x() < 0 && std::abs(t.y()) < 1e-9 * -t.x() && std::abs(t.z()) < 1e-9 * -t.x();
}

RectifiedStereo RectifiedStereo::Of(const StereoRig& rig) {
  return {rig.left.fx, rig.left.fy, rig.left.cx, rig.right.cx, rig.left.cy, rig.BaselineM()};
}

std::optional<Eigen::Vector3d> RectifiedStereo::PointOfDisparity(double u, double v, double disparity_px) const {
  const double d = disparity_px - (cx_left - cx_right);
  if (!(d > 0)) return std::nullopt;
  const double z = fx * baseline_m / d;
  return Eigen::Vector3d((u - cx_left) * z / fx, (v - cy) * z / fy, z);
}

}  // namespace rovernav
