#include "localize/association.h"

#include <algorithm>
#include <cmath>

namespace rovernav::localize {
namespace {

double WrapPi(double a) { return std::remainder(a, 2 * M_PI); }

Eigen::Matrix2d Rot(double yaw) {
  Eigen::Matrix2d R;
  R << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return R;
}

struct RoiPair {
  double distance_m;
  int a, b;
};

struct Scored {
  Alignment2d alignment;
  double score = 0;
  int inliers = 0;
};

bool InRegion(const Alignment2d& h, const SearchRegion& region) {
  if (region.unbounded) return true;
  if (std::abs(WrapPi(h.yaw_rad - region.prior.yaw_rad)) > region.yaw_radius_rad) return false;
  return (h.Apply(region.reference_site) - region.prior.Apply(region.reference_site)).norm() <= region.radius_m;
}

// MSAC-like score: each landmark adds 1 - d^2 / gate^2 for its nearest compatible ROI in the gate.
Scored Score(const LocalizationInput& input, const std::vector<int>& landmarks, const RoiIndex& index,
             const Alignment2d& h, const LocalizeOptions& options, std::vector<int>* scratch,
             std::vector<std::pair<int, int>>* ties) {
  Scored s{h, 0, 0};
  const double gate2 = options.gate_m * options.gate_m;
  for (int l : landmarks) {
    const RoverLandmark& lm = input.landmarks[l];
    const Eigen::Vector2d p = h.Apply(lm.p_site.head<2>());
    index.Near(p, options.gate_m, scratch);
    double best = gate2;
    int best_roi = -1;
    for (int r : *scratch) {
      const OrbitalRoi& roi = input.rois[r];
      if (roi.cls != lm.cls || !SizesCompatible(lm.size_m, roi.size_m, options)) continue;
      const double d2 = (roi.p_map - p).squaredNorm();
      if (d2 < best) {
        best = d2;
        best_roi = r;
      }
    }
    if (best_roi >= 0) {
      s.score += 1 - best / gate2;
      ++s.inliers;
      if (ties) ties->push_back({l, best_roi});
    }
  }
  return s;
}

// Least-squares 2-D rigid alignment of landmark (site) to ROI (map) positions.
Alignment2d Procrustes(const LocalizationInput& input, const std::vector<std::pair<int, int>>& ties) {
  Eigen::Vector2d ms = Eigen::Vector2d::Zero(), mm = Eigen::Vector2d::Zero();
  for (auto [l, r] : ties) {
    ms += input.landmarks[l].p_site.head<2>();
    mm += input.rois[r].p_map;
  }
  ms /= static_cast<double>(ties.size());
  mm /= static_cast<double>(ties.size());
  double sxx = 0, sxy = 0;
  for (auto [l, r] : ties) {
    const Eigen::Vector2d a = input.landmarks[l].p_site.head<2>() - ms, b = input.rois[r].p_map - mm;
    sxx += a.dot(b);
    sxy += a.x() * b.y() - a.y() * b.x();
  }
  Alignment2d h;
  h.yaw_rad = std::atan2(sxy, sxx);
  h.t_m = mm - Rot(h.yaw_rad) * ms;
  return h;
}

// Keeps the landmark nearest to each ROI.
std::vector<std::pair<int, int>> UniqueByRoi(const LocalizationInput& input, std::vector<std::pair<int, int>> ties,
                                             const std::vector<Eigen::Vector2d>* p_map,
                                             const std::vector<int>* landmark_order, const Alignment2d* h) {
  auto position = [&](std::size_t i) -> Eigen::Vector2d {
    if (p_map) {
      const auto it = std::find(landmark_order->begin(), landmark_order->end(), ties[i].first);
      return (*p_map)[static_cast<std::size_t>(it - landmark_order->begin())];
    }
    return h->Apply(input.landmarks[ties[i].first].p_site.head<2>());
  };
  std::vector<double> d(ties.size());
  for (std::size_t i = 0; i < ties.size(); ++i) d[i] = (position(i) - input.rois[ties[i].second].p_map).norm();
  std::vector<std::size_t> order(ties.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d[a] < d[b]; });
  std::vector<char> used(input.rois.size(), 0);
  std::vector<std::pair<int, int>> out;
  for (std::size_t i : order) {
    if (used[static_cast<std::size_t>(ties[i].second)]) continue;
    used[static_cast<std::size_t>(ties[i].second)] = 1;
    out.push_back(ties[i]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

Eigen::Vector2d Alignment2d::Apply(const Eigen::Vector2d& p) const { return Rot(yaw_rad) * p + t_m; }

Alignment2d Alignment2d::Inverse() const {
  Alignment2d inv;
  inv.yaw_rad = -yaw_rad;
  inv.t_m = -(Rot(-yaw_rad) * t_m);
  return inv;
}

Alignment2d Alignment2d::Compose(const Alignment2d& rhs) const {
  Alignment2d out;
  out.yaw_rad = WrapPi(yaw_rad + rhs.yaw_rad);
  out.t_m = Rot(yaw_rad) * rhs.t_m + t_m;
  return out;
}

RoiIndex::RoiIndex(const std::vector<OrbitalRoi>& rois, double cell_m) : rois_(&rois), cell_m_(cell_m) {
  cells_.reserve(rois.size());
  for (std::size_t i = 0; i < rois.size(); ++i) {
    const auto ix = static_cast<std::int64_t>(std::floor(rois[i].p_map.x() / cell_m_));
    const auto iy = static_cast<std::int64_t>(std::floor(rois[i].p_map.y() / cell_m_));
    cells_.push_back({Key(ix, iy), static_cast<int>(i)});
  }
  std::sort(cells_.begin(), cells_.end());
}

void RoiIndex::Near(const Eigen::Vector2d& p, double radius_m, std::vector<int>* out) const {
  out->clear();
  const auto x0 = static_cast<std::int64_t>(std::floor((p.x() - radius_m) / cell_m_));
  const auto x1 = static_cast<std::int64_t>(std::floor((p.x() + radius_m) / cell_m_));
  const auto y0 = static_cast<std::int64_t>(std::floor((p.y() - radius_m) / cell_m_));
  const auto y1 = static_cast<std::int64_t>(std::floor((p.y() + radius_m) / cell_m_));
  const double r2 = radius_m * radius_m;
  for (std::int64_t ix = x0; ix <= x1; ++ix) {
    for (std::int64_t iy = y0; iy <= y1; ++iy) {
      const std::int64_t key = Key(ix, iy);
      auto it = std::lower_bound(cells_.begin(), cells_.end(), std::pair<std::int64_t, int>{key, -1});
      for (; it != cells_.end() && it->first == key; ++it) {
        if (((*rois_)[static_cast<std::size_t>(it->second)].p_map - p).squaredNorm() <= r2) out->push_back(it->second);
      }
    }
  }
}

bool SizesCompatible(double a_m, double b_m, const LocalizeOptions& options) {
  return std::abs(a_m - b_m) <= options.size_tol_rel * std::max(a_m, b_m) + options.size_tol_abs_m;
}

WindowMatch MatchWindow(const LocalizationInput& input, const std::vector<int>& window, const RoiIndex& index,
                        const SearchRegion& region, const LocalizeOptions& options, std::mt19937_64& rng) {
  WindowMatch match;
  if (window.size() < 2) return match;
  // ROIs the region can reach: within radius + window extent of the prior placement.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (int l : window) centroid += input.landmarks[l].p_site.head<2>();
  centroid /= static_cast<double>(window.size());
  double extent_m = 0;
  for (int l : window) extent_m = std::max(extent_m, (input.landmarks[l].p_site.head<2>() - centroid).norm());
  std::vector<int> candidates;
  if (region.unbounded) {
    for (std::size_t i = 0; i < input.rois.size(); ++i) candidates.push_back(static_cast<int>(i));
  } else {
    index.Near(region.prior.Apply(centroid), region.radius_m + extent_m + 1, &candidates);
  }
  double area_m2 = region.unbounded ? std::max(1.0, (input.tile_bounds_m[2] - input.tile_bounds_m[0]) *
                                                        (input.tile_bounds_m[3] - input.tile_bounds_m[1]))
                                    : M_PI * std::pow(region.radius_m + extent_m + 1, 2);
  // Pairs of candidate ROIs by distance.
  std::vector<RoiPair> pairs;
  std::vector<int> near;
  for (int a : candidates) {
    index.Near(input.rois[a].p_map, options.pair_max_m, &near);
    for (int b : near) {
      if (b == a || input.rois[a].cls != input.rois[b].cls) continue;
      const double d = (input.rois[a].p_map - input.rois[b].p_map).norm();
      if (d >= options.pair_min_m - options.pair_length_tol_m) pairs.push_back({d, a, b});  // both orders
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const RoiPair& x, const RoiPair& y) { return x.distance_m < y.distance_m; });
  // Chance: a random placement of a landmark finds a compatible ROI in the gate with this probability.
  match.chance_inliers = 2 + static_cast<double>(window.size() - 2) *
                                 std::min(1.0, static_cast<double>(candidates.size()) / area_m2 * M_PI *
                                                   options.gate_m * options.gate_m);
  // Landmark pairs, a seeded sample.
  std::vector<std::pair<int, int>> landmark_pairs;
  for (std::size_t i = 0; i < window.size(); ++i) {
    for (std::size_t j = i + 1; j < window.size(); ++j) {
      const RoverLandmark &a = input.landmarks[window[i]], &b = input.landmarks[window[j]];
      if (a.cls != b.cls) continue;
      const double d = (a.p_site.head<2>() - b.p_site.head<2>()).norm();
      if (d >= options.pair_min_m && d <= options.pair_max_m) landmark_pairs.push_back({window[i], window[j]});
    }
  }
  std::shuffle(landmark_pairs.begin(), landmark_pairs.end(), rng);
  if (static_cast<int>(landmark_pairs.size()) > options.max_landmark_pairs) landmark_pairs.resize(options.max_landmark_pairs);

  constexpr std::size_t kTop = 24;
  std::vector<Scored> top;
  std::vector<int> scratch;
  for (auto [la, lb] : landmark_pairs) {
    const RoverLandmark &a = input.landmarks[la], &b = input.landmarks[lb];
    const Eigen::Vector2d ab = b.p_site.head<2>() - a.p_site.head<2>();
    const double d = ab.norm();
    auto it = std::lower_bound(pairs.begin(), pairs.end(), d - options.pair_length_tol_m,
                               [](const RoiPair& p, double v) { return p.distance_m < v; });
    for (; it != pairs.end() && it->distance_m <= d + options.pair_length_tol_m; ++it) {
      const OrbitalRoi &ra = input.rois[it->a], &rb = input.rois[it->b];
      if (ra.cls != a.cls || !SizesCompatible(a.size_m, ra.size_m, options) ||
          !SizesCompatible(b.size_m, rb.size_m, options)) {
        continue;
      }
      const Eigen::Vector2d rr = rb.p_map - ra.p_map;
      Alignment2d h;
      h.yaw_rad = WrapPi(std::atan2(rr.y(), rr.x()) - std::atan2(ab.y(), ab.x()));
      h.t_m = 0.5 * (ra.p_map + rb.p_map) - Rot(h.yaw_rad) * (0.5 * (a.p_site.head<2>() + b.p_site.head<2>()));
      if (!InRegion(h, region)) continue;
      ++match.hypotheses;
      const Scored s = Score(input, window, index, h, options, &scratch, nullptr);
      if (top.size() < kTop || s.score > top.back().score) {
        top.push_back(s);
        std::sort(top.begin(), top.end(), [](const Scored& x, const Scored& y) { return x.score > y.score; });
        if (top.size() > kTop) top.pop_back();
      }
    }
  }
  // Refine the top hypotheses on their inliers, then keep distinct ones.
  std::vector<std::pair<Scored, std::vector<std::pair<int, int>>>> refined;
  for (const Scored& s0 : top) {
    Scored s = s0;
    std::vector<std::pair<int, int>> ties;
    for (int pass = 0; pass < 3; ++pass) {
      ties.clear();
      s = Score(input, window, index, s.alignment, options, &scratch, &ties);
      ties = UniqueByRoi(input, ties, nullptr, nullptr, &s.alignment);
      if (ties.size() < 3) break;
      const Alignment2d h = Procrustes(input, ties);
      if (!InRegion(h, region)) break;
      s.alignment = h;
    }
    ties.clear();
    s = Score(input, window, index, s.alignment, options, &scratch, &ties);
    ties = UniqueByRoi(input, ties, nullptr, nullptr, &s.alignment);
    s.inliers = static_cast<int>(ties.size());
    refined.push_back({s, ties});
  }
  std::sort(refined.begin(), refined.end(),
            [](const auto& x, const auto& y) { return x.first.inliers != y.first.inliers ? x.first.inliers > y.first.inliers
                                                                                          : x.first.score > y.first.score; });
  if (refined.empty() || refined.front().first.inliers < 3) return match;
  const Scored& best = refined.front().first;
  match.found = true;
  match.alignment = best.alignment;
  match.ties = refined.front().second;
  match.inliers = best.inliers;
  match.score = best.score;
  // Runner-up: the best hypothesis that places the window elsewhere (beyond two gates anywhere on it).
  for (std::size_t i = 1; i < refined.size(); ++i) {
    const Alignment2d& h = refined[i].first.alignment;
    const double apart_m = std::max((h.Apply(centroid) - best.alignment.Apply(centroid)).norm(),
                                    std::abs(WrapPi(h.yaw_rad - best.alignment.yaw_rad)) * extent_m);
    if (apart_m > 2 * options.gate_m) {
      match.runner_up_inliers = refined[i].first.inliers;
      match.runner_up_score = refined[i].first.score;
      break;
    }
  }
  return match;
}

std::vector<std::pair<int, int>> GatedTies(const LocalizationInput& input, const std::vector<int>& landmarks,
                                           const std::vector<Eigen::Vector2d>& p_map, const RoiIndex& index,
                                           double gate_m, const LocalizeOptions& options) {
  std::vector<std::pair<int, int>> ties;
  std::vector<int> near;
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const RoverLandmark& lm = input.landmarks[landmarks[i]];
    index.Near(p_map[i], gate_m, &near);
    double best = gate_m * gate_m;
    int best_roi = -1;
    for (int r : near) {
      const OrbitalRoi& roi = input.rois[r];
      if (roi.cls != lm.cls || !SizesCompatible(lm.size_m, roi.size_m, options)) continue;
      const double d2 = (roi.p_map - p_map[i]).squaredNorm();
      if (d2 <= best) {
        best = d2;
        best_roi = r;
      }
    }
    if (best_roi >= 0) ties.push_back({landmarks[i], best_roi});
  }
  return UniqueByRoi(input, ties, &p_map, &landmarks, nullptr);
}

}  // namespace rovernav::localize
