#pragma once
// A pinhole traverse re-imaged through CAHVOR eyes: the stage tests' way to run a CAHV-family
// rig against the simulator's truth without a simulator of CAHV cameras.
#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "geometry/cahv.h"
#include "geometry/stereo_rig.h"

namespace rovernav::testing {

// The CAHVOR model of a pinhole camera (no distortion of its own) with radial terms R added, in
// the camera frame (C = 0, A = z, O = A).
CahvModel CahvorOfPinhole(const PinholeIntrinsics& intrinsics, const Eigen::Vector3d& R);

// The rig's two eyes as CAHVOR models in the body frame.
struct CahvorEyes {
  CahvModel left, right;
};
CahvorEyes CahvorEyesOf(const StereoRig& pinhole, const Eigen::Vector3d& R);

// Copies the simulated scene `scene` (traverse/ and truth/) to `out`, keeping only rig `rig`, whose
// images and truth depth maps are warped into its CAHVOR eyes (CahvorEyesOf): each CAHVOR pixel
// takes the pinhole image at its ray (bilinear; depth nearest, 0 outside). Truth depth stays
// the coordinate along the optical axis, which for these models is along A.
void WriteCahvorScene(const std::filesystem::path& scene, const std::filesystem::path& out, const std::string& rig,
                      const Eigen::Vector3d& R);

}  // namespace rovernav::testing
