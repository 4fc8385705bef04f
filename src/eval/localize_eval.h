#pragma once
// `rovernav eval localize`: a stored localization run against the frames' ground-truth poses
// (frames.truth_*): horizontal errors over all keyframes, the same for VO alone (anchored on the
// true first keyframe), and a top-view PNG over the orthoimage. pipeline::EvaluateLocalization
// reads the run and its keyframes and draws the plot; ScoreLocalization computes the errors.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/transform.h"

namespace rovernav::eval {

struct LocalizeEvaluation {
  std::int64_t run_id = 0;
  std::string decision, reason;
  int keyframes = 0;
  double rms_error_m = NAN, max_error_m = NAN, final_error_m = NAN;  // NaN when not localized
  double vo_only_rms_error_m = NAN, vo_only_final_error_m = NAN;
  int ties = 0;
  double solve_s = 0;
  std::string plot_note;  // what the plot shows or why it has no orthoimage behind it
};

struct LocalizeEvalOptions {
  std::string traverse;
  std::optional<std::int64_t> run_id;  // default: the traverse's latest run
  std::string plot_path;               // top-view PNG; empty: none
};

// A stored run as the scoring needs it.
struct LocalizationRunTruth {
  std::int64_t run_id = 0;
  std::string decision, reason;
  int ties = 0;
  double solve_s = 0;
  std::vector<Rigid3d> T_site_body_truth;  // per keyframe (at least 2)
  std::vector<Rigid3d> T_site_body_vo;     // per keyframe
  struct Pose {
    std::size_t keyframe = 0;              // index into the keyframes
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // map frame
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  };
  std::vector<Pose> localized;             // the run's poses of keyframes (when localized)
};

// The tracks the errors were computed on, for the plot.
struct LocalizationTracks {
  std::vector<Eigen::Vector3d> truth, vo, localized;
  std::vector<Eigen::Matrix3d> covariance;
};

// Errors of a localized run over its poses and of VO alone anchored on the true first keyframe.
// A localized run without poses is an InputError naming `where`.
LocalizeEvaluation ScoreLocalization(const LocalizationRunTruth& run, const std::string& where,
                                     LocalizationTracks* tracks = nullptr);

}  // namespace rovernav::eval
