#pragma once
// Refinement with Ceres (issue 9): keyframe poses (6-DoF), landmark positions and the alignment
// T_map_site (yaw, t) as parameters; VO relative-pose factors with their covariances, stereo
// reprojection of the observations, landmark-to-ROI ties (horizontal with the tile's pixel scale
// as sigma, elevation from the DEM) under a Huber loss; the first keyframe is held fixed in the
// site frame (the gauge), so the alignment carries the absolute position. Marginal covariances
// from ceres::Covariance, propagated to the map frame.
#include <utility>
#include <vector>

#include "localize/types.h"

namespace rovernav::localize {

struct RefinementState {
  std::vector<Rigid3d> T_site_body;         // per keyframe
  std::vector<Eigen::Vector3d> p_site;      // per landmark
  Eigen::Vector4d alignment = Eigen::Vector4d::Zero();  // yaw_rad, tx, ty, tz of T_map_site
};

struct RefinementOutput {
  RefinementState state;
  bool usable = false;                      // Ceres returned a usable solution
  std::string brief_report;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double solve_s = 0, covariance_s = 0;
  bool covariance_ok = false;
  Eigen::Matrix4d alignment_covariance = Eigen::Matrix4d::Zero();
  std::vector<Eigen::Matrix3d> position_covariance;   // map frame, per keyframe
  std::vector<double> yaw_sigma_rad;                  // map frame, per keyframe
  std::vector<Eigen::Matrix3d> landmark_covariance;   // map frame, per landmark
  // Per landmark: every observation beyond the robust loss at the solution, untied: out of the
  // covariance (and zero there), no localized position.
  std::vector<char> landmark_rejected;
  // Per keyframe (0 for the first): the whitened VO residual's squared norm at the solution, 6 dof.
  std::vector<double> vo_chi2;
};

// ties: (landmark index, roi index). Landmarks without observations or ties stay at their value.
RefinementOutput Refine(const LocalizationInput& input, const RefinementState& initial,
                        const std::vector<std::pair<int, int>>& ties, const LocalizeOptions& options,
                        bool compute_covariance);

// Map frame of the refined state: T_map_site = (Rz(yaw), t).
Rigid3d AlignmentTransform(const Eigen::Vector4d& alignment);

}  // namespace rovernav::localize
