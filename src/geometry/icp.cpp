#include "geometry/icp.h"

#include <cmath>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
// The one index type used, not flann.hpp: its flann::Index instantiates every index type FLANN has.
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>

#include "geometry/absolute_orientation.h"

namespace rovernav {

std::string IcpOptions::Validate() const {
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(max_correspondence_m > 0)) return "max_correspondence_m must be > 0";
  if (!(convergence_m >= 0)) return "convergence_m must be >= 0";
  if (min_correspondences < 6) return "min_correspondences must be >= 6";
  if (normal_neighbours < 3) return "normal_neighbours must be >= 3";
  if (!(min_planarity >= 0 && min_planarity < 1)) return "min_planarity must be in [0, 1)";
  if (!(plane_sigma_m > 0)) return "plane_sigma_m must be > 0";
  return "";
}

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// Each target point's normal: the least-variance direction of its nearest neighbours; zero where
// they lie on one line (one image row of a far, sparsely sampled ground), whose smallest direction
// is arbitrary across the line.
std::vector<Eigen::Vector3d> PlaneNormals(const std::vector<Eigen::Vector3d>& target, const flann::Matrix<double>& dataset,
                                          flann::KDTreeSingleIndex<flann::L2<double>>& index, const IcpOptions& options) {
  const int k = std::min<int>(options.normal_neighbours, static_cast<int>(target.size()));
  std::vector<int> neighbours(target.size() * static_cast<std::size_t>(k));
  std::vector<double> neighbour_dist(neighbours.size());
  flann::Matrix<int> indices(neighbours.data(), target.size(), static_cast<std::size_t>(k));
  flann::Matrix<double> dists(neighbour_dist.data(), target.size(), static_cast<std::size_t>(k));
  index.knnSearch(dataset, indices, dists, static_cast<std::size_t>(k), flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED));
  std::vector<Eigen::Vector3d> normals(target.size());
  for (std::size_t i = 0; i < target.size(); ++i) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j = 0; j < k; ++j) mean += target[static_cast<std::size_t>(neighbours[i * k + j])];
    mean /= k;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (int j = 0; j < k; ++j) {
      const Eigen::Vector3d d = target[static_cast<std::size_t>(neighbours[i * k + j])] - mean;
      scatter += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    const bool planar = eigen.eigenvalues()(1) >= options.min_planarity * eigen.eigenvalues()(2);
    normals[i] = planar ? Eigen::Vector3d(eigen.eigenvectors().col(0)) : Eigen::Vector3d::Zero();
  }
  return normals;
}

// One point-to-plane step (w, t): minimises sum ((R p + t - q) . n)^2 / plane_sigma^2 with
// R = I + [w]x, rows [p x n, n] (w, t) = (q - p) . n, plus the prior's |correction + (w, t)|^2 in
// its sigmas (correction: the steps taken so far).
Vector6d PointToPlaneStep(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                          const std::vector<Eigen::Vector3d>& to_normals, const Vector6d& correction,
                          const IcpOptions& options) {
  Eigen::Matrix<double, 6, 6> AtA = Eigen::Matrix<double, 6, 6>::Zero();
  Vector6d Atb = Vector6d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d& n = to_normals[i];
    Vector6d a;
    a << from[i].cross(n), n;
    AtA += a * a.transpose();
    Atb += a * (to[i] - from[i]).dot(n);
  }
  const double plane_weight = 1 / (options.plane_sigma_m * options.plane_sigma_m);
  Eigen::Matrix<double, 6, 6> H = plane_weight * AtA;
  Vector6d g = plane_weight * Atb;
  if (options.prior_sigma_m > 0 && options.prior_sigma_rad > 0) {
    Vector6d prior_weight;
    prior_weight << Eigen::Vector3d::Constant(1 / (options.prior_sigma_rad * options.prior_sigma_rad)),
        Eigen::Vector3d::Constant(1 / (options.prior_sigma_m * options.prior_sigma_m));
    H += prior_weight.asDiagonal();
    g -= prior_weight.cwiseProduct(correction);
  } else {
    H += 1e-9 * Eigen::Matrix<double, 6, 6>::Identity();
  }
  return H.ldlt().solve(g);
}

}  // namespace

std::optional<IcpResult> Icp(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                             const Rigid3d& T_target_source_initial, const IcpOptions& options) {
  if (static_cast<int>(source.size()) < options.min_correspondences ||
      static_cast<int>(target.size()) < options.min_correspondences)
    return std::nullopt;
  std::vector<double> target_xyz;
  target_xyz.reserve(3 * target.size());
  for (const Eigen::Vector3d& p : target) target_xyz.insert(target_xyz.end(), {p.x(), p.y(), p.z()});
  const flann::Matrix<double> dataset(target_xyz.data(), target.size(), 3);
  flann::KDTreeSingleIndex<flann::L2<double>> index(dataset, flann::KDTreeSingleIndexParams(10));
  index.buildIndex();
  const double gate_sq = options.max_correspondence_m * options.max_correspondence_m;
  const std::vector<Eigen::Vector3d> normals =
      options.point_to_plane ? PlaneNormals(target, dataset, index, options) : std::vector<Eigen::Vector3d>{};
  IcpResult result;
  result.T_target_source = T_target_source_initial;
  std::vector<double> query(3 * source.size());
  std::vector<int> nearest(source.size());
  std::vector<double> distance_sq(source.size());
  Vector6d correction = Vector6d::Zero();  // (w, t) applied to the initial motion (point-to-plane)
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    result.iterations = iteration;
    for (std::size_t i = 0; i < source.size(); ++i) {
      const Eigen::Vector3d p = result.T_target_source * source[i];
      query[3 * i] = p.x();
      query[3 * i + 1] = p.y();
      query[3 * i + 2] = p.z();
    }
    flann::Matrix<double> queries(query.data(), source.size(), 3);
    flann::Matrix<int> indices(nearest.data(), source.size(), 1);
    flann::Matrix<double> dists(distance_sq.data(), source.size(), 1);
    index.knnSearch(queries, indices, dists, 1, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED));
    std::vector<Eigen::Vector3d> from, to, to_normals;
    for (std::size_t i = 0; i < source.size(); ++i) {
      if (nearest[i] < 0 || distance_sq[i] > gate_sq) continue;
      const auto j = static_cast<std::size_t>(nearest[i]);
      if (options.point_to_plane && normals[j].isZero()) continue;
      from.push_back(Eigen::Vector3d(query[3 * i], query[3 * i + 1], query[3 * i + 2]));
      to.push_back(target[j]);
      if (options.point_to_plane) to_normals.push_back(normals[j]);
    }
    result.correspondences = static_cast<int>(from.size());
    if (result.correspondences < options.min_correspondences) return std::nullopt;
    std::optional<Rigid3d> step;
    if (options.point_to_plane) {
      const Vector6d x = PointToPlaneStep(from, to, to_normals, correction, options);
      if (!x.allFinite()) return std::nullopt;
      correction += x;  // small steps: rotation vectors add
      Rigid3d T = Rigid3d::Identity();
      const Eigen::Vector3d w = x.head<3>();
      if (w.norm() > 0) T.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
      T.translation() = x.tail<3>();
      step = T;
    } else {
      step = HornAbsoluteOrientation(from, to);
    }
    if (!step) return std::nullopt;
    result.T_target_source = *step * result.T_target_source;
    double sum_sq = 0;
    for (std::size_t i = 0; i < from.size(); ++i) {
      const Eigen::Vector3d r = *step * from[i] - to[i];
      sum_sq += options.point_to_plane ? std::pow(r.dot(to_normals[i]), 2) : r.squaredNorm();
    }
    result.rms_m = std::sqrt(sum_sq / static_cast<double>(from.size()));
    // The step's largest displacement over the cloud's extent: its translation plus rotation angle
    // times a 10 m lever.
    const double moved_m = step->translation().norm() + Eigen::AngleAxisd(step->linear()).angle() * 10.0;
    if (moved_m < options.convergence_m) {
      result.converged = true;
      break;
    }
  }
  return result;
}

}  // namespace rovernav
