#pragma once
// A KITTI odometry sequence (io/kitti_sequence.h) as a real-data check of the VO.
#include <string>
#include <vector>

#include "io/kitti_sequence.h"
#include "vo/stereo_odometry.h"

namespace rovernav::vo {


struct KittiCheck {
  int frames = 0;
  double distance_m = 0;        // ground-truth path length
  double final_error_m = 0;     // |t_vo - t_truth| at the last frame
  double final_error_pct = 0;   // final_error_m / distance_m * 100
  double max_error_m = 0;
  double final_rotation_error_deg = 0;
  double mean_ms_per_frame = 0;  // wall time of ProcessFrame (image loading excluded)
  int min_inliers = 0;
  int lost_frames = 0;
  std::vector<Rigid3d> T_first_left;  // VO trajectory of the left camera in frame 0's coordinates
};

// Runs StereoOdometry over the sequence and compares with the ground truth.
KittiCheck RunKittiCheck(const io::KittiSequence& sequence, const StereoOdometryOptions& options);

// Options tuned for KITTI's 1241x376 images (more corners, wider disparity range).
StereoOdometryOptions KittiOptions();

}  // namespace rovernav::vo
