#include "stereo/ground_fit.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "geometry/ransac.h"
#include "stereo/points.h"

namespace rovernav::stereo {
namespace {

// RANSAC's estimator (geometry/ransac.h): a plane through three points, its up on the camera's
// side and within the tilt bound of the attitude's; the residual is the distance to it.
struct PlaneEstimator {
  struct Model {
    Eigen::Vector3d up;
    double offset;  // up . p = offset on the plane
  };
  static constexpr int kMinSamples = 3;
  const std::vector<Eigen::Vector3d>& points;
  Eigen::Vector3d up_attitude;
  double min_cos;

  std::optional<Model> Fit(const std::vector<int>& sample) const {
    const Eigen::Vector3d &a = points[sample[0]], &b = points[sample[1]], &c = points[sample[2]];
    Eigen::Vector3d up = (b - a).cross(c - a);
    if (up.norm() < 1e-9) return std::nullopt;
    up.normalize();
    if (up.dot(up_attitude) < 0) up = -up;
    if (up.dot(up_attitude) < min_cos) return std::nullopt;
    return Model{up, up.dot(a)};
  }
  double Residual(const Model& m, int i) const { return std::abs(m.up.dot(points[i]) - m.offset); }
  int NumData() const { return static_cast<int>(points.size()); }
};

}  // namespace

std::string GroundFitOptions::Validate() const {
  if (pyramid_level < 0 || pyramid_level > 6) return "pyramid_level must be in [0, 6]";
  if (num_planes < 2) return "num_planes must be >= 2";
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m)) return "need 0 < min_depth_m < max_depth_m";
  if (!(max_range_m > 0)) return "max_range_m must be positive";
  if (!(inlier_m > 0)) return "inlier_m must be positive";
  if (iterations < 1) return "iterations must be >= 1";
  if (!(max_tilt_deg > 0 && max_tilt_deg < 90)) return "max_tilt_deg must be in (0, 90)";
  if (!(min_inlier_share > 0 && min_inlier_share <= 1)) return "min_inlier_share must be in (0, 1]";
  if (min_points < 3) return "min_points must be >= 3";
  return {};
}

std::optional<GroundFit> FitGroundPlane(const cv::Mat& left, const cv::Mat& right, const StereoRig& rig,
                                        const GroundPlane& attitude, const GroundFitOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty()) {
    throw std::invalid_argument("ground fit: " + problem);
  }
  SweepOptions coarse;
  coarse.family = PlaneFamily::kFrontoParallel;
  coarse.pyramid_level = options.pyramid_level;
  coarse.num_planes = options.num_planes;
  coarse.min_depth_m = options.min_depth_m, coarse.max_depth_m = options.max_depth_m;
  coarse.window_size = options.window_size;
  const DepthResult depth = SpaceSweep(coarse).Run(left, right, rig);
  std::vector<DepthPoint> all = PointsFromDepth(depth.depth_m, depth.camera, cv::Mat(), 0.1, options.max_range_m);
  // At most ~4000 points, evenly spread: enough for a plane, and the fit stays a few milliseconds.
  std::vector<Eigen::Vector3d> points;
  const std::size_t stride = std::max<std::size_t>(1, all.size() / 4000);
  for (std::size_t i = 0; i < all.size(); i += stride) points.push_back(all[i].p);
  if (static_cast<int>(points.size()) < options.min_points) return std::nullopt;

  const Eigen::Vector3d up_attitude = attitude.up_left.normalized();
  const double min_cos = std::cos(options.max_tilt_deg * M_PI / 180);
  const PlaneEstimator estimator{points, up_attitude, min_cos};
  RansacOptions ransac;
  ransac.inlier_threshold = options.inlier_m;
  ransac.max_iterations = options.iterations;
  ransac.min_iterations = std::min(50, options.iterations);
  ransac.seed = 29;
  const RansacResult<PlaneEstimator::Model> found = Ransac(estimator, ransac);
  if (!found.model || found.inliers.size() < options.min_inlier_share * static_cast<double>(points.size())) {
    return std::nullopt;
  }

  // Least squares on the inliers: the normal is the smallest principal axis of their scatter.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const int i : found.inliers) mean += points[i];
  mean /= static_cast<double>(found.inliers.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const int i : found.inliers) scatter += (points[i] - mean) * (points[i] - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  Eigen::Vector3d up = solver.eigenvectors().col(0).normalized();
  if (up.dot(up_attitude) < 0) up = -up;
  if (up.dot(up_attitude) < min_cos) return std::nullopt;
  // The camera (the origin) above the plane: up . p = -height for the plane's points.
  const double height_m = -up.dot(mean);
  if (!(height_m > 0)) return std::nullopt;

  std::vector<double> heights;
  heights.reserve(points.size());
  for (const Eigen::Vector3d& p : points) heights.push_back(up.dot(p) + height_m);
  std::sort(heights.begin(), heights.end());
  GroundFit fit;
  fit.low_height_m = heights[heights.size() * 2 / 100];
  fit.high_height_m = heights[heights.size() * 98 / 100];
  fit.plane.up_left = up;
  fit.plane.camera_height_m = height_m;
  fit.points = static_cast<int>(points.size());
  fit.inliers = static_cast<int>(found.inliers.size());
  fit.tilt_deg = std::acos(std::clamp(up.dot(up_attitude), -1.0, 1.0)) * 180 / M_PI;
  return fit;
}

SweepOptions WithFittedGround(const SweepOptions& base, const GroundFit& fit) {
  SweepOptions o = base;
  o.ground = fit.plane;
  o.min_height_m = std::min(base.min_height_m, fit.low_height_m - 0.05);
  o.max_height_m = std::min(std::max(base.max_height_m, fit.high_height_m + 0.05), 0.9 * fit.plane.camera_height_m);
  return o;
}

}  // namespace rovernav::stereo
