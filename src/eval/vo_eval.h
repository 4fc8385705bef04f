#pragma once
// `rovernav eval vo`: VO poses against the ground-truth poses of the same frames
// (pipeline::EvaluateVisualOdometry reads them from the store and draws the plot).
#include <string>
#include <vector>

#include "geometry/transform.h"

namespace rovernav::eval {

struct SegmentError {
  double length_m = 0;
  double error_pct = 0;  // mean translation error over all segments of that length, % of length
  int segments = 0;
};

struct VoEvaluation {
  int frames = 0;
  double distance_m = 0;           // ground-truth path length
  double final_error_m = 0;
  double final_error_pct = 0;
  double max_error_m = 0;
  double rot_error_deg_per_m = 0;  // final rotation error over the distance
  double wheel_final_error_m = -1; // the wheel-odometry prior's final error (-1: no prior)
  std::vector<SegmentError> segments;  // 10/20/50 m, or 10/20/50 % of a traverse under 100 m
};

// What to score; read by pipeline::EvaluateVisualOdometry.
struct VoEvalOptions {
  std::string traverse;
  std::string rig;  // empty: the traverse's primary rig
  std::string plot_path;  // top-view PNG (truth, VO, wheel odometry); empty: none
};

// truth[i] and estimate[i] are the poses of one frame (at least 2 frames); wheel is the
// wheel-odometry prior of the same frames, or empty when some frame has none.
VoEvaluation ScoreVisualOdometry(const std::vector<Rigid3d>& truth, const std::vector<Rigid3d>& estimate,
                                 const std::vector<Rigid3d>& wheel);

}  // namespace rovernav::eval
