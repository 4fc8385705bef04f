#include "localize/localizer.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/robust_stats.h"
#include "core/stopwatch.h"
#include "core/units.h"
#include "localize/association.h"
#include "localize/refinement.h"

namespace rovernav::localize {
namespace {


struct Window {
  int first_keyframe = 0, last_keyframe = 0;
  double center_path_m = 0;
  std::vector<int> landmarks;
};

bool Verify(const WindowMatch& m, int landmarks, const LocalizeOptions& o, WindowEvidence* e) {
  e->inliers = m.inliers;
  e->runner_up_inliers = m.runner_up_inliers;
  e->chance_inliers = m.chance_inliers;
  e->ambiguity_ratio = m.score / std::max(m.runner_up_score, 1.0);
  std::ostringstream note;
  if (!m.found) {
    note << "no hypothesis with 3 ties among " << m.hypotheses;
  } else if (m.inliers < o.min_inliers) {
    note << m.inliers << " ties < " << o.min_inliers;
  } else if (m.inliers < o.min_inlier_fraction * landmarks) {
    note << m.inliers << " ties of " << landmarks << " landmarks < " << o.min_inlier_fraction;
  } else if (m.inliers < 2 * m.chance_inliers + 2) {
    note << m.inliers << " ties not above chance (" << m.chance_inliers << ")";
  } else if (e->ambiguity_ratio < o.min_ambiguity_ratio) {
    note << "ambiguous: runner-up " << m.runner_up_inliers << " ties, ratio " << e->ambiguity_ratio;
  } else {
    note << m.inliers << " ties, ratio " << e->ambiguity_ratio << " over " << m.hypotheses << " hypotheses";
    e->verified = true;
  }
  e->note = note.str();
  return e->verified;
}

// The correction that moves VO's site frame into the map frame as the windows found it,
// interpolated along the path between verified windows (held beyond the first and last).
Alignment2d CorrectionAt(double path_m, const std::vector<std::pair<double, Alignment2d>>& knots) {
  if (path_m <= knots.front().first) return knots.front().second;
  if (path_m >= knots.back().first) return knots.back().second;
  auto it = std::lower_bound(knots.begin(), knots.end(), path_m,
                             [](const auto& k, double v) { return k.first < v; });
  const auto& [s1, a1] = *it;
  const auto& [s0, a0] = *(it - 1);
  const double w = (path_m - s0) / std::max(s1 - s0, 1e-9);
  Alignment2d out;
  out.yaw_rad = a0.yaw_rad + w * std::remainder(a1.yaw_rad - a0.yaw_rad, 2 * M_PI);
  out.t_m = (1 - w) * a0.t_m + w * a1.t_m;
  return out;
}

void ValidateInput(const LocalizationInput& input) {
  if (input.keyframes.empty()) throw InputError("localize: no keyframes");
  const std::string camera = input.camera.Validate();
  if (!camera.empty()) throw InputError("localize: camera: " + camera);
  if (!(input.pixel_scale_m > 0)) throw InputError("localize: pixel_scale_m must be > 0");
  for (const RoverLandmark& l : input.landmarks) {
    for (const Observation& o : l.observations) {
      if (o.keyframe < 0 || o.keyframe >= static_cast<int>(input.keyframes.size())) {
        throw InputError("localize: landmark " + std::to_string(l.landmark_id) + " observed in keyframe " +
                         std::to_string(o.keyframe) + ", which does not exist");
      }
      if (!(o.sigma_px > 0) || !(o.disparity_px > 0)) {
        throw InputError("localize: landmark " + std::to_string(l.landmark_id) +
                         " has an observation with sigma_px or disparity_px <= 0");
      }
    }
  }
}

}  // namespace

const char* ClassName(LandmarkClass c) { return c == LandmarkClass::kRock ? "rock" : "outcrop"; }

std::string StereoCamera::Validate() const {
  if (!(fx_px > 0 && fy_px > 0)) return "focal lengths must be > 0";
  if (!(baseline_m > 0)) return "baseline_m must be > 0";
  return {};
}

std::string LocalizeOptions::Validate() const {
  if (!(prior_sigma_m > 0) || !std::isfinite(prior_sigma_m)) return "prior_sigma_m must be > 0";
  if (!(prior_sigma_deg > 0) || !(prior_sigma_deg <= 180)) return "prior_sigma_deg must be in (0, 180]";
  if (!(search_sigmas > 0)) return "search_sigmas must be > 0";
  if (!(window_path_m > 0) || !(window_max_path_m >= window_path_m)) return "need 0 < window_path_m <= window_max_path_m";
  if (window_min_landmarks < 0) return "window_min_landmarks must be >= 0";
  if (!(pair_min_m >= 0 && pair_max_m > pair_min_m)) return "need 0 <= pair_min_m < pair_max_m";
  if (!(gate_m > 0)) return "gate_m must be > 0";
  if (min_inliers < 3) return "min_inliers must be >= 3";
  if (!(tie_sigma_px > 0) || !(dem_sigma_m > 0) || !(huber_sigmas > 0)) return "sigmas must be > 0";
  if (max_iterations < 1 || association_rounds < 0) return "max_iterations >= 1 and association_rounds >= 0";
  return {};
}

LocalizationResult Localize(const LocalizationInput& input, const LocalizeOptions& options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw InputError("localize options: " + invalid);
  ValidateInput(input);
  const auto association_start = std::chrono::steady_clock::now();
  LocalizationResult result;
  const std::size_t n_kf = input.keyframes.size(), n_lm = input.landmarks.size();
  std::mt19937_64 rng(options.seed);

  // Windows of traverse by VO path length; a landmark belongs to the window of its first observation.
  std::vector<double> path_m(n_kf, 0.0);
  for (std::size_t k = 1; k < n_kf; ++k) {
    path_m[k] = path_m[k - 1] + (input.keyframes[k].T_site_body.translation() -
                                 input.keyframes[k - 1].T_site_body.translation()).norm();
  }
  // A window closes after window_path_m once it has window_min_landmarks first seen in it (sparse
  // terrain gets longer windows), and at window_max_path_m whatever it has.
  std::vector<int> first_seen(n_kf, 0);
  for (const RoverLandmark& l : input.landmarks) {
    if (l.observations.empty()) continue;
    int first = l.observations.front().keyframe;
    for (const Observation& o : l.observations) first = std::min(first, o.keyframe);
    ++first_seen[static_cast<std::size_t>(first)];
  }
  std::vector<Window> windows;
  int window_landmarks = 0;
  for (std::size_t k = 0; k < n_kf; ++k) {
    const double length_m = windows.empty() ? 0 : path_m[k] - path_m[static_cast<std::size_t>(windows.back().first_keyframe)];
    if (windows.empty() || (length_m >= options.window_path_m && window_landmarks >= options.window_min_landmarks) ||
        length_m >= options.window_max_path_m) {
      windows.push_back({static_cast<int>(k), static_cast<int>(k), 0, {}});
      window_landmarks = 0;
    }
    windows.back().last_keyframe = static_cast<int>(k);
    window_landmarks += first_seen[k];
  }
  // A short tail joins the window before it.
  if (windows.size() > 1 && path_m.back() - path_m[static_cast<std::size_t>(windows.back().first_keyframe)] <
                                0.5 * options.window_path_m) {
    windows[windows.size() - 2].last_keyframe = windows.back().last_keyframe;
    windows.pop_back();
  }
  std::vector<int> window_of_keyframe(n_kf);
  for (std::size_t w = 0; w < windows.size(); ++w) {
    for (int k = windows[w].first_keyframe; k <= windows[w].last_keyframe; ++k) window_of_keyframe[k] = static_cast<int>(w);
    windows[w].center_path_m = 0.5 * (path_m[windows[w].first_keyframe] + path_m[windows[w].last_keyframe]);
  }
  std::vector<int> observed;
  for (std::size_t l = 0; l < n_lm; ++l) {
    const auto& obs = input.landmarks[l].observations;
    if (obs.empty()) continue;
    observed.push_back(static_cast<int>(l));
    const int first = std::min_element(obs.begin(), obs.end(), [](auto& a, auto& b) { return a.keyframe < b.keyframe; })->keyframe;
    windows[static_cast<std::size_t>(window_of_keyframe[first])].landmarks.push_back(static_cast<int>(l));
  }

  const RoiIndex index(input.rois, 5.0);
  const Eigen::Vector2d start_site = input.keyframes.front().T_site_body.translation().head<2>();
  std::vector<WindowMatch> matches(windows.size());
  result.windows.resize(windows.size());
  auto search = [&](std::size_t w, const SearchRegion& region) {
    matches[w] = MatchWindow(input, windows[w].landmarks, index, region, options, rng);
    WindowEvidence& e = result.windows[w];
    e = WindowEvidence{};
    e.first_keyframe = windows[w].first_keyframe;
    e.last_keyframe = windows[w].last_keyframe;
    e.landmarks = static_cast<int>(windows[w].landmarks.size());
    e.search_radius_m = region.unbounded ? INFINITY : region.radius_m;
    return Verify(matches[w], e.landmarks, options, &e);
  };
  // Anchor: the first window verified under the prior (or anywhere on the tile with --lost).
  for (std::size_t w = 0; w < windows.size() && result.anchor_window < 0; ++w) {
    SearchRegion region;
    region.unbounded = options.lost;
    region.reference_site = start_site;
    region.radius_m = options.search_sigmas * options.prior_sigma_m + options.chain_drift_fraction * windows[w].center_path_m;
    region.yaw_radius_rad = std::min(M_PI, options.search_sigmas * options.prior_sigma_deg * kDegToRad);
    if (search(w, region)) result.anchor_window = static_cast<int>(w);
  }
  std::ostringstream reason;
  std::vector<std::pair<int, int>> ties;
  std::vector<std::pair<double, Alignment2d>> knots;
  int eligible = 0, verified = 0;
  if (result.anchor_window >= 0) {
    // Chain outward from the anchor: each window searched near the last verified one.
    const auto anchor = static_cast<std::size_t>(result.anchor_window);
    for (int direction : {+1, -1}) {
      std::size_t last = anchor;
      for (auto w = static_cast<std::ptrdiff_t>(anchor) + direction; w >= 0 && w < static_cast<std::ptrdiff_t>(windows.size());
           w += direction) {
        const auto wi = static_cast<std::size_t>(w);
        const double gap_m = std::abs(windows[wi].center_path_m - windows[last].center_path_m);
        SearchRegion region;
        region.prior = matches[last].alignment;
        region.reference_site = Eigen::Vector2d::Zero();
        for (int l : windows[wi].landmarks) region.reference_site += input.landmarks[l].p_site.head<2>();
        if (!windows[wi].landmarks.empty()) region.reference_site /= static_cast<double>(windows[wi].landmarks.size());
        region.radius_m = options.chain_radius_m + options.chain_drift_fraction * gap_m;
        region.yaw_radius_rad = (options.chain_yaw_deg + 0.02 * gap_m) * kDegToRad;
        if (search(wi, region)) last = wi;
      }
    }
    for (std::size_t w = 0; w < windows.size(); ++w) {
      if (static_cast<int>(windows[w].landmarks.size()) >= options.min_inliers) ++eligible;
      if (!result.windows[w].verified) continue;
      ++verified;
      ties.insert(ties.end(), matches[w].ties.begin(), matches[w].ties.end());
      knots.push_back({windows[w].center_path_m, matches[w].alignment});
    }
  }
  result.association_s = SecondsSince(association_start);

  // Not localized before refinement: VO poses as they are, with the prior alignment.
  auto fill_unlocalized = [&](const std::string& why) {
    result.localized = false;
    result.decision = "not_localized";
    result.reason = why;
    result.T_map_body.clear();
    for (const Keyframe& kf : input.keyframes) result.T_map_body.push_back(kf.T_site_body);
    result.position_covariance.assign(n_kf, Eigen::Matrix3d::Zero());
    result.yaw_sigma_rad.assign(n_kf, 0.0);
    result.landmark_map.clear();
    for (const RoverLandmark& l : input.landmarks) result.landmark_map.push_back(l.p_site);
    result.landmark_covariance.assign(n_lm, Eigen::Matrix3d::Zero());
    result.landmark_rejected.assign(n_lm, 0);
    return result;
  };
  if (result.anchor_window < 0) {
    int best = 0;
    std::string note = "no windows";
    for (const WindowEvidence& e : result.windows) {
      if (e.inliers >= best) {
        best = e.inliers;
        note = e.note;
      }
    }
    reason << "no window's alignment was verified under the " << (options.lost ? "whole-tile" : "prior") << " search ("
           << windows.size() << " windows; best: " << note << ")";
    return fill_unlocalized(reason.str());
  }

  // Initial state: VO poses and landmarks moved by the interpolated window corrections.
  std::sort(knots.begin(), knots.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const Alignment2d anchor_alignment = matches[static_cast<std::size_t>(result.anchor_window)].alignment;
  const Alignment2d anchor_inverse = anchor_alignment.Inverse();
  auto correction_site = [&](double s) {  // in the site frame: anchor^-1 * window alignment
    const Alignment2d c = anchor_inverse.Compose(CorrectionAt(s, knots));
    Rigid3d T = Rigid3d::Identity();
    T.linear() = Eigen::AngleAxisd(c.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation().head<2>() = c.t_m;
    return T;
  };
  RefinementState state;
  const Rigid3d first_correction = correction_site(0.0);
  for (std::size_t k = 0; k < n_kf; ++k) {
    // Keep the first keyframe (the gauge) where VO put it: corrections relative to the first one.
    state.T_site_body.push_back(first_correction.inverse() * correction_site(path_m[k]) * input.keyframes[k].T_site_body);
  }
  state.p_site.resize(n_lm);
  for (std::size_t l = 0; l < n_lm; ++l) {
    const auto& obs = input.landmarks[l].observations;
    const double s = obs.empty() ? 0.0 : path_m[static_cast<std::size_t>(obs.front().keyframe)];
    state.p_site[l] = first_correction.inverse() * correction_site(s) * input.landmarks[l].p_site;
  }
  {
    // T_map_site = anchor * first_correction (so that the first keyframe maps where the anchor put it).
    const Alignment2d fc{std::atan2(first_correction.linear()(1, 0), first_correction.linear()(0, 0)),
                         first_correction.translation().head<2>()};
    const Alignment2d a = anchor_alignment.Compose(fc);
    std::vector<double> dz;
    for (auto [l, r] : ties) {
      if (input.rois[r].elevation_m) dz.push_back(*input.rois[r].elevation_m - state.p_site[l].z());
    }
    double tz = 0;
    if (!dz.empty()) tz = MedianInPlace(dz);
    state.alignment << a.yaw_rad, a.t_m.x(), a.t_m.y(), tz;
  }

  std::vector<int> landmark_window(n_lm, -1);
  for (std::size_t w = 0; w < windows.size(); ++w) {
    for (int l : windows[w].landmarks) landmark_window[static_cast<std::size_t>(l)] = static_cast<int>(w);
  }
  // A window is confirmed when its landmarks found their ROIs again under the refined solution.
  auto is_confirmed = [&](int refined_ties, int landmarks) {
    return refined_ties >= 3 && refined_ties >= options.min_confirmed_fraction * landmarks;
  };
  auto ties_per_window = [&](const std::vector<std::pair<int, int>>& tie_list) {
    std::vector<int> per_window(windows.size(), 0);
    for (auto [l, r] : tie_list) ++per_window[static_cast<std::size_t>(landmark_window[static_cast<std::size_t>(l)])];
    return per_window;
  };
  // The ties of a window that the refined solution does not confirm are chance ties: they would
  // hold its keyframes (with a small covariance) wherever they happen to fit.
  auto drop_unconfirmed = [&](std::vector<std::pair<int, int>>* gated) {
    const std::vector<int> per_window = ties_per_window(*gated);
    std::erase_if(*gated, [&](const std::pair<int, int>& tie) {
      const auto w = static_cast<std::size_t>(landmark_window[static_cast<std::size_t>(tie.first)]);
      return !is_confirmed(per_window[w], static_cast<int>(windows[w].landmarks.size()));
    });
  };

  // Refine, re-associate every landmark with the refined solution, refine again.
  RefinementOutput refined;
  double solve_s = 0;
  for (int round = 0; round <= options.association_rounds; ++round) {
    const bool last = round == options.association_rounds;
    refined = Refine(input, state, ties, options, last && options.compute_covariance);
    solve_s += refined.solve_s;
    state = refined.state;
    if (last || !refined.usable) break;
    const Rigid3d T_map_site = AlignmentTransform(state.alignment);
    std::vector<Eigen::Vector2d> p_map;
    for (int l : observed) p_map.push_back((T_map_site * state.p_site[static_cast<std::size_t>(l)]).head<2>());
    const double gate_m = std::min(options.gate_m, 4 * options.tie_sigma_px * input.pixel_scale_m + 0.3);
    ties = GatedTies(input, observed, p_map, index, gate_m, options);
    drop_unconfirmed(&ties);
  }
  result.solve_s = solve_s + refined.covariance_s;
  result.covariance_s = refined.covariance_s;
  result.ceres_summary = refined.brief_report;
  result.ceres_iterations = refined.iterations;
  result.initial_cost = refined.initial_cost;
  result.final_cost = refined.final_cost;
  result.covariance_ok = refined.covariance_ok;

  const Rigid3d T_map_site = AlignmentTransform(state.alignment);
  const double sigma_h = options.tie_sigma_px * input.pixel_scale_m;
  double sum2 = 0;
  for (auto [l, r] : ties) {
    Tie tie;
    tie.landmark = l;
    tie.roi = r;
    const Eigen::Vector3d p = T_map_site * state.p_site[static_cast<std::size_t>(l)];
    tie.residual_m = p.head<2>() - input.rois[r].p_map;
    tie.elevation_residual_m = input.rois[r].elevation_m ? p.z() - *input.rois[r].elevation_m : NAN;
    sum2 += tie.residual_m.squaredNorm() / (sigma_h * sigma_h);
    result.ties.push_back(tie);
  }
  result.normalized_tie_rms = ties.empty() ? INFINITY : std::sqrt(sum2 / (2.0 * static_cast<double>(ties.size())));
  // Windows confirmed by the refined solution: their landmarks found their ROIs again.
  const std::vector<int> refined_per_window = ties_per_window(ties);
  int confirmed = 0;
  for (std::size_t w = 0; w < windows.size(); ++w) {
    WindowEvidence& e = result.windows[w];
    e.refined_ties = refined_per_window[w];
    e.confirmed = is_confirmed(e.refined_ties, e.landmarks);
    if (e.confirmed && e.landmarks >= options.min_inliers) ++confirmed;
    double chi2 = 0;
    int steps = 0;
    for (int k = std::max(1, windows[w].first_keyframe); k <= windows[w].last_keyframe; ++k, ++steps)
      chi2 += refined.vo_chi2[static_cast<std::size_t>(k)];
    e.vo_chi2_per_dof = steps > 0 ? chi2 / (6.0 * steps) : 0;
  }
  if (!refined.usable) return fill_unlocalized("the refinement failed: " + refined.brief_report);
  // A lone window may be a fluke: a second one must agree (unless there is only one).
  if (confirmed < options.min_verified_window_fraction * std::max(eligible, 1) || confirmed < std::min(2, eligible)) {
    reason << "only " << confirmed << " of " << eligible << " windows with enough landmarks were confirmed by the "
           << "refined solution (" << verified << " verified before it)";
    return fill_unlocalized(reason.str());
  }
  if (static_cast<int>(ties.size()) < options.min_total_ties) {
    reason << "only " << ties.size() << " ties after refinement (< " << options.min_total_ties << ")";
    return fill_unlocalized(reason.str());
  }
  if (result.normalized_tie_rms > options.max_normalized_tie_rms) {
    reason << "the refined ties do not fit: normalized RMS " << result.normalized_tie_rms << " > "
           << options.max_normalized_tie_rms;
    return fill_unlocalized(reason.str());
  }
  // A stretch of traverse without ties drifts with VO: "localized" claims every keyframe, so the
  // marginal covariance must back it up everywhere.
  if (options.compute_covariance) {
    if (!refined.covariance_ok) return fill_unlocalized("the marginal covariance could not be computed (rank-deficient problem)");
    double worst_sigma_m = 0;
    std::size_t worst = 0;
    for (std::size_t k = 0; k < n_kf; ++k) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(refined.position_covariance[k].topLeftCorner<2, 2>());
      const double sigma_m = std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
      if (sigma_m > worst_sigma_m) {
        worst_sigma_m = sigma_m;
        worst = k;
      }
    }
    if (worst_sigma_m > options.max_position_sigma_m) {
      reason << "keyframe " << worst << " (" << path_m[worst] << " m along the traverse) has a horizontal 1-sigma of "
             << worst_sigma_m << " m > " << options.max_position_sigma_m << " m: too few ties near it";
      return fill_unlocalized(reason.str());
    }
  }
  result.localized = true;
  result.decision = "localized";
  reason << verified << " of " << eligible << " windows verified, " << confirmed << " confirmed (anchor window " << result.anchor_window << ", "
         << result.windows[static_cast<std::size_t>(result.anchor_window)].note << "), " << ties.size()
         << " ties, normalized tie RMS " << result.normalized_tie_rms;
  result.reason = reason.str();
  result.yaw_rad = state.alignment[0];
  result.translation_m = state.alignment.tail<3>();
  result.alignment_covariance = refined.alignment_covariance;
  for (std::size_t k = 0; k < n_kf; ++k) result.T_map_body.push_back(T_map_site * state.T_site_body[k]);
  result.position_covariance = refined.position_covariance;
  result.yaw_sigma_rad = refined.yaw_sigma_rad;
  for (std::size_t l = 0; l < n_lm; ++l) result.landmark_map.push_back(T_map_site * state.p_site[l]);
  result.landmark_covariance = refined.landmark_covariance;
  result.landmark_rejected = refined.landmark_rejected;
  return result;
}

}  // namespace rovernav::localize
