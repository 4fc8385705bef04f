#pragma once
// A synthetic traverse for localization tests and the evaluation harness: a smooth path over
// gentle terrain, a Poisson rock field, VO with a random-walk drift whose covariance is the one
// reported, stereo observations of rocks in the left camera, and an orbital tile's ROIs (rocks
// large enough for the pixel scale, with centroid noise, DEM elevations and spurious detections).
#include <cstdint>
#include <vector>

#include "localize/types.h"

namespace rovernav::localize::testing {

struct SyntheticOptions {
  double path_length_m = 200;
  double keyframe_spacing_m = 1.0;
  double rock_density_per_m2 = 0.02;   // rocks >= min_rock_size_m
  double min_rock_size_m = 0.3;
  double mean_extra_size_m = 0.4;      // sizes: min + exponential(mean)
  double outcrop_fraction = 0.1;
  double margin_m = 120;               // rock field beyond the path's bounding box
  // VO noise per keyframe step (right perturbation): the covariance handed to localization.
  double vo_yaw_sigma_deg = 0.06;
  double vo_tilt_sigma_deg = 0.02;
  double vo_translation_sigma_fraction = 0.01;  // of the step, per axis
  // Prior: VO starts at the true start moved by this much (random direction) and rotated.
  double prior_offset_m = 30;
  double prior_yaw_deg = 10;
  // Rover sensing.
  double pixel_sigma = 0.3;
  double min_range_m = 2, max_range_m = 12;
  int max_observations = 10;
  double rover_size_sigma_fraction = 0.15;
  double spurious_landmark_fraction = 0.1;  // rover landmarks that are not in the orbital tile
  // Orbital tile.
  double pixel_scale_m = 0.25;
  double min_orbital_size_m = 0.5;      // 2 pixels
  double orbital_detection_rate = 0.9;
  double roi_sigma_px = 1.0;          // the tie sigma localization assumes
  double orbital_size_sigma_fraction = 0.1;
  double dem_sigma_m = 0.2;
  double spurious_roi_fraction = 0.2;   // of all ROIs
  bool wrong_tile = false;              // ROIs of another rock field (the tile does not contain the traverse)
  bool noise_free = false;              // no VO, pixel, ROI or DEM noise (and no spurious detections)
  std::uint64_t seed = 1;
};

struct SyntheticTraverse {
  LocalizationInput input;
  std::vector<Rigid3d> truth_T_map_body;         // per keyframe
  std::vector<Eigen::Vector3d> truth_landmark_map;  // per landmark (spurious: their own truth)
  std::vector<int> truth_roi;                    // per landmark: the ROI of its rock, or -1
  double truth_yaw_rad = 0;                      // T_map_site
  Eigen::Vector3d truth_translation_m = Eigen::Vector3d::Zero();
};

SyntheticTraverse MakeSyntheticTraverse(const SyntheticOptions& options);

// Horizontal errors against the truth.
struct TrajectoryErrors {
  double rms_m = 0, max_m = 0, final_m = 0;
};
TrajectoryErrors HorizontalErrors(const std::vector<Rigid3d>& estimate, const std::vector<Rigid3d>& truth);
// VO alone, anchored on the true first pose.
std::vector<Rigid3d> VoOnlyAnchored(const LocalizationInput& input, const Rigid3d& truth_first);

}  // namespace rovernav::localize::testing
