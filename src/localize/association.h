#pragma once
// Association of rover landmarks with orbital ROIs that does not trust the prior (issue 9): per
// window of traverse, hypotheses of the 2-D alignment from pairs of landmarks matched to pairs of
// ROIs of the same distance, class and compatible sizes (seed 002 section 5, geometric matching of
// landmark constellations), scored by gated nearest-ROI inliers, refined by 2-D Procrustes, and
// verified against the runner-up hypothesis and the inliers a random hypothesis would get.
#include <Eigen/Core>
#include <random>
#include <utility>
#include <vector>

#include "localize/types.h"

namespace rovernav::localize {

// p_map = Rz(yaw) p_site + t (horizontal part of T_map_site).
struct Alignment2d {
  double yaw_rad = 0;
  Eigen::Vector2d t_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d Apply(const Eigen::Vector2d& p) const;
  Alignment2d Inverse() const;
  Alignment2d Compose(const Alignment2d& rhs) const;  // this * rhs
};

// Where to search: hypotheses whose yaw is within yaw_radius_rad of the prior's and that move the
// reference point within radius_m of where the prior puts it; unbounded searches everything.
struct SearchRegion {
  Alignment2d prior;
  Eigen::Vector2d reference_site = Eigen::Vector2d::Zero();
  double radius_m = 0;
  double yaw_radius_rad = 0;
  bool unbounded = false;
};

struct WindowMatch {
  bool found = false;           // some hypothesis had >= 3 inliers
  Alignment2d alignment;
  std::vector<std::pair<int, int>> ties;  // (landmark index, roi index), one landmark per ROI
  int inliers = 0;
  int runner_up_inliers = 0;
  double score = 0, runner_up_score = 0;
  double chance_inliers = 0;    // expected inliers of a random hypothesis in the search area
  int hypotheses = 0;
};

// A grid over the ROIs for gated nearest-neighbour look-ups.
class RoiIndex {
 public:
  RoiIndex(const std::vector<OrbitalRoi>& rois, double cell_m);
  // ROI indices within radius_m of p_map.
  void Near(const Eigen::Vector2d& p_map, double radius_m, std::vector<int>* out) const;
  const std::vector<OrbitalRoi>& rois() const { return *rois_; }

 private:
  std::int64_t Key(std::int64_t ix, std::int64_t iy) const { return ix * 1000003LL + iy; }
  const std::vector<OrbitalRoi>* rois_;
  double cell_m_;
  std::vector<std::pair<std::int64_t, int>> cells_;  // (cell key, roi index), sorted
};

bool SizesCompatible(double a_m, double b_m, const LocalizeOptions& options);

// Best alignment of the window's landmarks (indices into input.landmarks, their p_site) to the ROIs.
WindowMatch MatchWindow(const LocalizationInput& input, const std::vector<int>& window_landmarks,
                        const RoiIndex& index, const SearchRegion& region, const LocalizeOptions& options,
                        std::mt19937_64& rng);

// Gated ties of landmarks at p_map (horizontal) to compatible ROIs, one landmark per ROI (the nearest).
std::vector<std::pair<int, int>> GatedTies(const LocalizationInput& input, const std::vector<int>& landmarks,
                                           const std::vector<Eigen::Vector2d>& p_map, const RoiIndex& index,
                                           double gate_m, const LocalizeOptions& options);

}  // namespace rovernav::localize
