#pragma once
// Inputs and outputs of localization against an orbital tile (seed 002 section 5: rover landmarks
// matched to orbital ROIs). Store-free plain structs: src/pipeline fills them from the store.
//
// Frames: the "site" frame is where VO placed the rover (ENU, x east, y north, z up, metres, as
// the prior put it); the "map" frame is the same ENU site frame as the orbital tile places things
// (ROI centroids converted from the tile's CRS). Localization finds the alignment T_map_site
// (yaw about z + translation; VO is gravity-aligned) and refines poses and landmarks.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "geometry/transform.h"

namespace rovernav::localize {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

enum class LandmarkClass { kRock, kOutcrop };
const char* ClassName(LandmarkClass c);

struct Keyframe {
  std::int64_t frame_id = 0;      // caller's id, carried to the output
  Rigid3d T_site_body = Rigid3d::Identity();  // as VO placed it
  // Measured motion from the previous keyframe (ignored on the first): T_prev_body_curr_body and
  // its covariance over the right perturbation (wx wy wz vx vy vz), rad^2 and m^2 (schema 0002).
  Rigid3d T_prev_curr = Rigid3d::Identity();
  Matrix6d covariance_prev_curr = Matrix6d::Identity() * 1e-4;
};

// A rectified stereo camera on the body: pixels (u, v) of the left image and disparity d.
struct StereoCamera {
  double fx_px = 500, fy_px = 500, cx_px = 320, cy_px = 240;
  double baseline_m = 0.3;
  Rigid3d T_body_cam = Rigid3d::Identity();  // left camera (z forward, x right, y down) in the body
  std::string Validate() const;              // empty when valid
};

struct Observation {
  int keyframe = 0;               // index into LocalizationInput::keyframes
  double u_px = 0, v_px = 0, disparity_px = 0;
  double sigma_px = 0.5;          // of u, v and disparity
};

struct RoverLandmark {
  std::int64_t landmark_id = 0;
  LandmarkClass cls = LandmarkClass::kRock;
  Eigen::Vector3d p_site = Eigen::Vector3d::Zero();  // as VO placed it
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 0.04;  // site frame, m^2
  double size_m = 0;              // equivalent diameter
  std::vector<Observation> observations;
};

struct OrbitalRoi {
  std::int64_t roi_id = 0;
  LandmarkClass cls = LandmarkClass::kRock;
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();  // east, north in the map frame, metres
  double size_m = 0;
  std::optional<double> elevation_m;                // map-frame z from the DEM
};

struct LocalizationInput {
  std::vector<Keyframe> keyframes;          // in traverse order
  std::vector<RoverLandmark> landmarks;
  std::vector<OrbitalRoi> rois;
  StereoCamera camera;
  double pixel_scale_m = 0.25;              // of the orthoimage: the horizontal sigma of a tie
  // The tile's extent in the map frame (min east, min north, max east, max north), for --lost.
  Eigen::Vector4d tile_bounds_m = Eigen::Vector4d::Zero();
};

struct LocalizeOptions {
  // Association search (prior uncertainty): the prior T_map_site is the identity.
  double prior_sigma_m = 50;
  double prior_sigma_deg = 15;
  double search_sigmas = 2.0;       // search radius = search_sigmas * prior sigma
  bool lost = false;                // search the whole tile and every heading
  double window_path_m = 80;        // landmarks are associated in windows of at least this much traverse ...
  int window_min_landmarks = 20;    // ... holding at least this many landmarks first seen in it ...
  double window_max_path_m = 250;   // ... or this much traverse whatever they hold
  double pair_min_m = 3, pair_max_m = 30;  // landmark pairs used as hypotheses
  double pair_length_tol_m = 0.6;   // |distance(landmarks) - distance(ROIs)| allowed
  double size_tol_rel = 0.5;        // sizes compatible when |a - b| <= tol * max(a, b) + size_tol_abs_m
  double size_tol_abs_m = 0.3;
  double gate_m = 1.0;              // association gate in the map frame
  int max_landmark_pairs = 150;     // per window, seeded sample
  int min_inliers = 8;              // a window's hypothesis needs this many ties
  double min_inlier_fraction = 0.3; // of the window's landmarks
  double min_ambiguity_ratio = 1.5; // best score / runner-up score
  double chain_radius_m = 3.0;      // search radius of a window next to a verified one ...
  double chain_drift_fraction = 0.05;  // ... plus this fraction of the path since it
  double chain_yaw_deg = 3.0;
  double min_verified_window_fraction = 0.5;  // of windows with >= min_inliers landmarks, confirmed after refinement
  double min_confirmed_fraction = 0.25;  // a window is confirmed when this share of its landmarks is tied
  int min_total_ties = 15;
  // Refinement.
  double tie_sigma_px = 1.0;        // horizontal tie sigma = tie_sigma_px * pixel_scale_m
  double dem_sigma_m = 0.5;         // elevation tie sigma
  double huber_sigmas = 2.0;        // robust loss scale (whitened residual units)
  int max_iterations = 50;
  int association_rounds = 2;       // re-associate with the refined solution this many times
  double max_normalized_tie_rms = 3.0;  // decision: refined ties must fit ...
  double max_position_sigma_m = 0.5;    // ... and every keyframe's horizontal 1-sigma be below this (2 sigma: 1 m)
  bool compute_covariance = true;
  std::uint64_t seed = 1;
  std::string Validate() const;     // empty when valid
};

struct Tie {
  int landmark = 0;                 // index into input landmarks
  int roi = 0;                      // index into input rois
  Eigen::Vector2d residual_m = Eigen::Vector2d::Zero();  // refined map position - ROI, east/north
  double elevation_residual_m = 0;  // NaN when the ROI has no elevation
};

struct WindowEvidence {
  int first_keyframe = 0, last_keyframe = 0;
  int landmarks = 0;
  int inliers = 0;
  double runner_up_inliers = 0;
  double ambiguity_ratio = 0;
  double chance_inliers = 0;        // expected inliers of a random hypothesis
  double search_radius_m = 0;
  bool verified = false;
  int refined_ties = 0;             // ties of its landmarks after the refinement
  bool confirmed = false;           // refined_ties >= 3 and >= min_confirmed_fraction of its landmarks
  double vo_chi2_per_dof = 0;       // mean whitened VO residual^2 per dof over its keyframes, refined
  std::string note;
};

struct LocalizationResult {
  bool localized = false;
  std::string decision;             // "localized" or "not_localized"
  std::string reason;               // why, in a sentence
  double yaw_rad = 0;               // T_map_site
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Matrix4d alignment_covariance = Eigen::Matrix4d::Zero();  // (yaw, tx, ty, tz)
  std::vector<Rigid3d> T_map_body;  // per keyframe (VO poses aligned when not localized)
  std::vector<Eigen::Matrix3d> position_covariance;  // per keyframe, map frame, m^2
  std::vector<double> yaw_sigma_rad;
  std::vector<Eigen::Vector3d> landmark_map;        // per landmark
  std::vector<Eigen::Matrix3d> landmark_covariance;
  // Per landmark: every observation beyond the robust loss at the solution (a landmark that
  // merged two rocks): left out of the covariance, no localized position.
  std::vector<char> landmark_rejected;
  std::vector<Tie> ties;
  std::vector<WindowEvidence> windows;
  int anchor_window = -1;
  double normalized_tie_rms = 0;
  std::string ceres_summary;        // BriefReport
  int ceres_iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double association_s = 0, solve_s = 0, covariance_s = 0;
  bool covariance_ok = false;
};

}  // namespace rovernav::localize
