#pragma once
// Iterative Closest Point, the refinement of consecutive stereo point clouds in
// 002_cc4ba08b552528cf.txt 4.3.1: nearest neighbours by an exact k-d tree (FLANN), pairs farther
// than a gate dropped. Point-to-point (Besl and McKay 1992, the paper's [29]): each step solved by
// Horn's absolute orientation. Point-to-plane (Chen and Medioni 1992, the default): each step
// minimises the distances to the target's local planes (normals from its nearest neighbours),
// linearised in the rotation. On a rover's ground-dominated clouds point-to-point drags the motion
// towards zero, because both clouds are sampled on the same pixel grid; the plane distance does
// not care where on the ground a point sits, so directions the ground leaves free keep the
// initial (VO) motion.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "geometry/transform.h"

namespace rovernav {

struct IcpOptions {
  int max_iterations = 50;
  double max_correspondence_m = 0.2;  // pairs farther apart than this are not used
  double convergence_m = 1e-3;        // stop when a step moves every point less than about this
  int min_correspondences = 50;       // fewer: no result
  bool point_to_plane = true;
  int normal_neighbours = 16;         // target points per normal (point-to-plane) ...
  double min_planarity = 0.05;        // ... which must spread in two directions: middle / largest eigenvalue
  // Point-to-plane is a MAP estimate: plane distances with this noise (stereo), and a Gaussian
  // prior on the correction to the initial motion with these sigmas (the initial motion's own
  // uncertainty). Mostly ground, the clouds barely constrain the motion along the ground and the
  // yaw: without the prior, noise walks them off (simulated atacama: 0.36 m per 0.5 m step).
  // A sigma <= 0: no prior.
  double plane_sigma_m = 0.02;
  double prior_sigma_m = 0.02;
  double prior_sigma_rad = 0.005;

  std::string Validate() const;  // empty when valid
};

struct IcpResult {
  Rigid3d T_target_source;  // target_i ~ T * source_i
  int correspondences = 0;  // in the last iteration
  double rms_m = 0;         // of those pairs after the last step (point-to-plane: plane distances)
  int iterations = 0;
  bool converged = false;
};

// nullopt when too few pairs fall within the gate, or Horn fails (degenerate pairs).
std::optional<IcpResult> Icp(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                             const Rigid3d& T_target_source_initial, const IcpOptions& options);

}  // namespace rovernav
