#include "eval/vo_eval.h"

#include <algorithm>
#include <cmath>

namespace rovernav::eval {
namespace {

std::vector<SegmentError> SegmentErrors(const std::vector<Rigid3d>& truth, const std::vector<Rigid3d>& estimate,
                                        const std::vector<double>& path_m, const std::vector<double>& lengths_m) {
  std::vector<SegmentError> errors;
  for (double length : lengths_m) {
    SegmentError e;
    e.length_m = length;
    double sum_pct = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      auto it = std::lower_bound(path_m.begin() + static_cast<std::ptrdiff_t>(i), path_m.end(), path_m[i] + length);
      if (it == path_m.end()) break;
      const std::size_t j = static_cast<std::size_t>(it - path_m.begin());
      const Rigid3d truth_ij = truth[i].inverse() * truth[j];
      const Rigid3d estimate_ij = estimate[i].inverse() * estimate[j];
      const Rigid3d error = truth_ij.inverse() * estimate_ij;
      sum_pct += error.translation().norm() / length * 100.0;
      ++e.segments;
    }
    if (e.segments > 0) e.error_pct = sum_pct / e.segments;
    errors.push_back(e);
  }
  return errors;
}

}  // namespace

VoEvaluation ScoreVisualOdometry(const std::vector<Rigid3d>& truth, const std::vector<Rigid3d>& estimate,
                                 const std::vector<Rigid3d>& wheel) {
  VoEvaluation e;
  e.frames = static_cast<int>(truth.size());
  std::vector<double> path_m = {0.0};
  for (std::size_t i = 1; i < truth.size(); ++i) {
    path_m.push_back(path_m.back() + (truth[i].translation() - truth[i - 1].translation()).norm());
  }
  e.distance_m = path_m.back();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    e.max_error_m = std::max(e.max_error_m, (estimate[i].translation() - truth[i].translation()).norm());
  }
  e.final_error_m = (estimate.back().translation() - truth.back().translation()).norm();
  e.final_error_pct = e.distance_m > 0 ? 100.0 * e.final_error_m / e.distance_m : 0;
  const Eigen::Matrix3d rotation_error = truth.back().linear().transpose() * estimate.back().linear();
  e.rot_error_deg_per_m = e.distance_m > 0 ? RotationAngleDeg(rotation_error) / e.distance_m : 0;
  if (wheel.size() == truth.size()) e.wheel_final_error_m = (wheel.back().translation() - truth.back().translation()).norm();
  const std::vector<double> lengths = e.distance_m >= 100 ? std::vector<double>{10, 20, 50}
                                                           : std::vector<double>{0.1 * e.distance_m, 0.2 * e.distance_m,
                                                                                 0.5 * e.distance_m};
  if (e.distance_m > 0) e.segments = SegmentErrors(truth, estimate, path_m, lengths);
  return e;
}

}  // namespace rovernav::eval
