// 001_e93c7ad28761889e.txt section 2.2.3: a candidate obstacle from its triangulated points, with
// the n-sigma depth outlier removal (Eq. 3), the height (Eq. 4) and the confidences (Eq. 5).
#include <algorithm>
#include <cmath>

#include "core/robust_stats.h"
#include "hazard/detector_steps.h"

namespace rovernav::hazard {

double HarmonicConfidence(double c_md, double c_std, double c_v) {
  if (!(c_md > 0 && c_std > 0 && c_v > 0)) return 0;
  return 3.0 / (1.0 / c_md + 1.0 / c_std + 1.0 / c_v);  // Eq. 5
}

namespace detail {
namespace {

double Clamp01(double value) { return std::clamp(value, 0.0, 1.0); }

std::pair<double, double> MeanAndStd(const std::vector<double>& values) {
  double sum = 0, sum_sq = 0;
  for (double v : values) sum += v;
  const double m = sum / values.size();
  for (double v : values) sum_sq += (v - m) * (v - m);
  return {m, std::sqrt(sum_sq / values.size())};
}

}  // namespace

int DenseClusterMinPoints(const std::vector<StereoPoint>& cluster, int points_in_boxes, const DetectorOptions::Dense& o) {
  const int full = o.min_points;
  const int n = static_cast<int>(cluster.size());
  if (!(o.min_points_range_m > 0) || n >= full || n < o.min_points_far) return full;
  // A rock's pixel count falls as 1 / range^2, so a fixed minimum drops small rocks at the
  // triangle's far edge (a 17 cm rock at 9 m keeps about 12 points above the grown elevation
  // threshold). Only clusters the segmentation (001 section 2.1) also saw get the lower minimum:
  // an image cue independent of the disparity, which stereo speckle outside the boxes lacks.
  if (2 * points_in_boxes < n) return full;
  std::vector<double> ranges_m;
  for (const StereoPoint& p : cluster) ranges_m.push_back(p.p_left.norm());
  const double range_m = QuantileInPlace(ranges_m, 0.5);
  if (range_m <= o.min_points_range_m) return full;
  const double shrink = (o.min_points_range_m / range_m) * (o.min_points_range_m / range_m);
  return std::max(o.min_points_far, static_cast<int>(std::lround(full * shrink)));
}

bool MakeCandidate(const std::vector<StereoPoint>& points, const BoxMatch& m, double ground_z, bool cluster,
                   int min_points, const DetectorOptions& o, double fy_px, ObstacleCandidate* out) {
  if (static_cast<int>(points.size()) < min_points) return false;
  // Eq. 3: depth D of every point, n-sigma removal.
  std::vector<double> depths;
  for (const StereoPoint& p : points) depths.push_back(p.p_left.norm());
  const auto [depth_mean, depth_sigma] = MeanAndStd(depths);
  std::vector<const StereoPoint*> inliers;
  std::vector<double> inlier_depths;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::abs(depths[i] - depth_mean) <= o.candidates.outlier_sigmas * depth_sigma) {
      inliers.push_back(&points[i]);
      inlier_depths.push_back(depths[i]);
    }
  }
  if (static_cast<int>(inliers.size()) < min_points) return false;

  ObstacleCandidate c;
  c.box_left = m.box;
  c.box_right = m.box_right;
  c.ncc = m.ncc;
  c.n_points = static_cast<int>(inliers.size());
  double z_min = 1e300, z_max = -1e300, v_min = 1e300, v_max = -1e300;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const StereoPoint* p : inliers) {
    sum += p->p_site;
    z_min = std::min(z_min, p->p_site.z());
    z_max = std::max(z_max, p->p_site.z());
    v_min = std::min(v_min, p->v_px);
    v_max = std::max(v_max, p->v_px);
  }
  c.position_site = sum / static_cast<double>(inliers.size());
  for (const StereoPoint* p : inliers) {
    c.radius_m = std::max(c.radius_m, (p->p_site - c.position_site).head<2>().norm());
  }
  if (o.dense.enabled && o.dense.height_quantile < 1) {
    // Dense points: max / min Zw as quantiles, so that a few mismatched pixels set no height.
    std::vector<double> zs;
    for (const StereoPoint* p : inliers) zs.push_back(p->p_site.z());
    z_max = QuantileInPlace(zs, o.dense.height_quantile);
    z_min = QuantileInPlace(zs, 1 - o.dense.height_quantile);
  }
  // Eq. 4; with ground-relative clusters the lowest point is the local ground under the cluster.
  c.height_m = std::isnan(ground_z) ? z_max - z_min : std::max(0.0, z_max - ground_z);
  std::vector<double> sorted = inlier_depths;
  c.median_depth_m = MedianInPlace(sorted);
  c.depth_std_m = MeanAndStd(inlier_depths).second;
  // Confidences of 2.2.3 (the paper names them but gives no formula; linear ramps here).
  const DetectorOptions::Candidates& k = o.candidates;
  c.c_md = Clamp01((k.zero_confidence_depth_m - c.median_depth_m) / (k.zero_confidence_depth_m - k.full_confidence_depth_m));
  c.c_std = Clamp01(1.0 - c.depth_std_m / k.max_depth_std_m);
  if (cluster) {
    // Vertical coverage of a cluster: its rows against the rows an object of its height spans at
    // its depth (fy h / d), since the cluster is a part of its box.
    const double expected_rows = fy_px * c.height_m / std::max(c.median_depth_m, 1e-6);
    c.c_v = expected_rows <= 1 ? 1.0 : Clamp01((v_max - v_min + 1) / expected_rows);
  } else {
    c.c_v = Clamp01((v_max - v_min) / std::max(1, m.box.height - 1));
  }
  c.c_h = HarmonicConfidence(c.c_md, c.c_std, c.c_v);
  *out = c;
  return true;
}

}  // namespace detail
}  // namespace rovernav::hazard
