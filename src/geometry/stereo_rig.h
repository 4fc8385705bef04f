#pragma once
// A calibrated stereo pair mounted on the rover body.
#include <Eigen/Core>
#include <optional>
#include <string>

#include "geometry/cahv.h"
#include "geometry/camera.h"
#include "geometry/transform.h"

namespace rovernav {

struct StereoRig {
  std::string name;  // "locam", "navcam", ...
  PinholeIntrinsics left;
  PinholeIntrinsics right;
  Rigid3d T_right_left = Rigid3d::Identity();  // p_right = T_right_left * p_left
  Rigid3d T_body_left = Rigid3d::Identity();   // left camera mounted on the rover body
  // A rig of CAHV-family cameras (cahv_rectify.h's CahvStereoRig) keeps the eyes' models as
  // labelled, in the body frame; left, right and the transforms are then their linearized,
  // rectified pinhole pair, which a stage sees once StereoRectifier has warped the images.
  std::optional<CahvModel> left_model, right_model;

  double BaselineM() const { return T_right_left.translation().norm(); }
  std::string Validate() const;  // empty when valid
};

struct TriangulatedPoint {
  Eigen::Vector3d p_left;        // in the left camera frame, metres
  double reprojection_error_px;  // mean over both views
};

// Midpoint triangulation of one correspondence (pixels, distorted). nullopt when the rays are
// (nearly) parallel (< ~1e-7 rad apart) or the point lies behind either camera. Throws InputError
// when the rig's intrinsics are invalid.
std::optional<TriangulatedPoint> Triangulate(const StereoRig& rig, const Eigen::Vector2d& pixel_left,
                                             const Eigen::Vector2d& pixel_right);

}  // namespace rovernav
