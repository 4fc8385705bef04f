#include "eval/localize_eval.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace rovernav::eval {
namespace {

struct Errors {
  double rms = 0, max = 0, final = 0;
};

Errors HorizontalErrors(const std::vector<Eigen::Vector3d>& estimate, const std::vector<Eigen::Vector3d>& truth) {
  Errors e;
  double sum2 = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double d = (estimate[k] - truth[k]).head<2>().norm();
    sum2 += d * d;
    e.max = std::max(e.max, d);
  }
  e.rms = std::sqrt(sum2 / static_cast<double>(truth.size()));
  e.final = (estimate.back() - truth.back()).head<2>().norm();
  return e;
}

}  // namespace

LocalizeEvaluation ScoreLocalization(const LocalizationRunTruth& run, const std::string& where,
                                     LocalizationTracks* tracks_out) {
  LocalizeEvaluation e;
  e.run_id = run.run_id;
  e.decision = run.decision;
  e.reason = run.reason;
  e.ties = run.ties;
  e.solve_s = run.solve_s;
  e.keyframes = static_cast<int>(run.T_site_body_truth.size());
  LocalizationTracks tracks;
  for (const Rigid3d& T : run.T_site_body_truth) tracks.truth.push_back(T.translation());
  if (tracks.truth.size() < 2) throw InputError(where + ": fewer than 2 keyframes to evaluate");
  // VO alone, anchored on the true first keyframe.
  const Rigid3d anchor = run.T_site_body_truth.front() * run.T_site_body_vo.front().inverse();
  for (const Rigid3d& T : run.T_site_body_vo) tracks.vo.push_back(anchor * T.translation());
  const Errors vo_errors = HorizontalErrors(tracks.vo, tracks.truth);
  e.vo_only_rms_error_m = vo_errors.rms;
  e.vo_only_final_error_m = vo_errors.final;
  if (run.decision == "localized") {
    std::vector<Eigen::Vector3d> truth_of_pose;
    for (const LocalizationRunTruth::Pose& p : run.localized) {
      tracks.localized.push_back(p.position);
      tracks.covariance.push_back(p.covariance);
      truth_of_pose.push_back(tracks.truth[p.keyframe]);
    }
    if (tracks.localized.empty()) throw InputError(where + ": localization run " + std::to_string(run.run_id) + " has no poses");
    const Errors errors = HorizontalErrors(tracks.localized, truth_of_pose);
    e.rms_error_m = errors.rms;
    e.max_error_m = errors.max;
    e.final_error_m = errors.final;
  }
  if (tracks_out) *tracks_out = std::move(tracks);
  return e;
}

}  // namespace rovernav::eval
