#pragma once
// A KITTI odometry sequence on disk. Layout: calib.txt (P0 and P1, 12 numbers each, with or without
// "P0:"), image_l|image_0 and image_r|image_1 with NNNNNN.png, optional poses.txt (3x4 [R|t] of the
// left camera per frame in frame 0's camera coordinates).
#include <string>
#include <vector>

#include "geometry/stereo_rig.h"

namespace rovernav::io {

struct KittiSequence {
  StereoRig rig;                          // rectified: identity rotation, baseline from P1
  std::vector<std::string> left_paths, right_paths;
  std::vector<Rigid3d> T_first_left_truth;  // empty without poses.txt
};

// Throws InputError naming the file when the layout or the calibration is wrong.
KittiSequence LoadKittiSequence(const std::string& directory, int max_frames = -1);

}  // namespace rovernav::io
