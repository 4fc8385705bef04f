#include "localize/options_json.h"

namespace rovernav::localize {

using config::Above;
using config::AtLeast;
using config::Between;

void Visit(config::Visitor& v, LocalizeOptions& o) {
  v.Number("prior_sigma_m", o.prior_sigma_m, "m", Above(0), "prior position uncertainty (search radius = search_sigmas x this)");
  v.Number("prior_sigma_deg", o.prior_sigma_deg, "deg", {0, 180, true, false}, "prior heading uncertainty");
  v.Number("search_sigmas", o.search_sigmas, "", Above(0), "search radius in prior sigmas");
  v.Flag("lost", o.lost, "ignore the prior: search the whole tile and every heading (also --lost)");
  v.Number("window_path_m", o.window_path_m, "m", Above(0), "association windows hold at least this much traverse ...");
  v.Integer("window_min_landmarks", o.window_min_landmarks, "", AtLeast(0), "... and this many landmarks first seen in it ...");
  v.Number("window_max_path_m", o.window_max_path_m, "m", Above(0), "... or this much traverse whatever they hold");
  v.Number("pair_min_m", o.pair_min_m, "m", AtLeast(0), "landmark pairs used as hypotheses: at least this far apart ...");
  v.Number("pair_max_m", o.pair_max_m, "m", Above(0), "... and at most this");
  v.Number("pair_length_tol_m", o.pair_length_tol_m, "m", AtLeast(0), "|distance(landmarks) - distance(ROIs)| allowed");
  v.Number("size_tol_rel", o.size_tol_rel, "", AtLeast(0), "sizes compatible when |a - b| <= this x max(a, b) + size_tol_abs_m");
  v.Number("size_tol_abs_m", o.size_tol_abs_m, "m", AtLeast(0), "see size_tol_rel");
  v.Number("gate_m", o.gate_m, "m", Above(0), "association gate: a landmark ties to a ROI within this distance");
  v.Integer("max_landmark_pairs", o.max_landmark_pairs, "", AtLeast(1), "hypotheses per window (seeded sample)");
  v.Integer("min_inliers", o.min_inliers, "", AtLeast(3), "a window's hypothesis needs this many ties");
  v.Number("min_inlier_fraction", o.min_inlier_fraction, "", Between(0, 1), "... and this share of the window's landmarks");
  v.Number("min_ambiguity_ratio", o.min_ambiguity_ratio, "", AtLeast(1), "best score / runner-up score at least");
  v.Number("chain_radius_m", o.chain_radius_m, "m", AtLeast(0), "search radius of a window next to a verified one ...");
  v.Number("chain_drift_fraction", o.chain_drift_fraction, "", AtLeast(0), "... plus this share of the path since it");
  v.Number("chain_yaw_deg", o.chain_yaw_deg, "deg", AtLeast(0), "yaw search of a chained window");
  v.Number("min_verified_window_fraction", o.min_verified_window_fraction, "", Between(0, 1),
           "share of windows confirmed after refinement needed to localize");
  v.Number("min_confirmed_fraction", o.min_confirmed_fraction, "", Between(0, 1),
           "a window is confirmed when this share of its landmarks is tied");
  v.Integer("min_total_ties", o.min_total_ties, "", AtLeast(0), "ties needed to localize");
  v.Number("tie_sigma_px", o.tie_sigma_px, "px", Above(0), "horizontal tie sigma in orthoimage pixels");
  v.Number("dem_sigma_m", o.dem_sigma_m, "m", Above(0), "elevation tie sigma");
  v.Number("huber_sigmas", o.huber_sigmas, "", Above(0), "robust loss scale, whitened residual units");
  v.Integer("max_iterations", o.max_iterations, "", AtLeast(1), "Ceres iterations");
  v.Integer("association_rounds", o.association_rounds, "", AtLeast(0), "re-associations with the refined solution");
  v.Number("max_normalized_tie_rms", o.max_normalized_tie_rms, "", Above(0), "decision: refined ties must fit within this ...");
  v.Number("max_position_sigma_m", o.max_position_sigma_m, "m", Above(0), "... and every keyframe's 1-sigma be below this");
  v.Flag("compute_covariance", o.compute_covariance, "marginal covariances of the keyframes");
  v.Integer("seed", o.seed, "", AtLeast(0), "seed of the landmark-pair sampling");
}

}  // namespace rovernav::localize
