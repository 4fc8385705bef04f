#pragma once
// Rover landmarks (002 sections 4.1.3 and 4.3): the stereo covariance of a ROI's 3D centroid, and
// the merging of the ROIs of consecutive frames into landmarks with the covariance of their mean.
// Pure functions: pipeline/roi_rover_stage places the ROIs and stores the landmarks.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geometry/rectified_stereo.h"

namespace rovernav::roi {

// The covariance (left camera frame, m^2) of a point triangulated from a rectified pair's
// disparity (4.1.3 Eq. 2 differentiated): the point is Z (x_n, y_n, 1) with x_n = (u - cx_left)/fx,
// y_n = (v - cy)/fy, Z = fx B / (d - (cx_left - cx_right)). A disparity error of
// disparity_sigma_px moves it along its viewing ray (sigma_Z = Z^2 / (fx B) sigma_d, with the
// cross terms of the ray (x_n, y_n, 1)); a pixel error of pixel_sigma_px moves it across the ray.
Eigen::Matrix3d StereoPointCovariance(const Eigen::Vector3d& p_left, const RectifiedStereo& stereo,
                                      double disparity_sigma_px, double pixel_sigma_px = 1.0);

// One ROI placed in the site frame.
struct LandmarkObservation {
  std::size_t roi_index = 0;               // the caller's index of the ROI
  std::int64_t frame_id = 0;
  Eigen::Vector3d p_site = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // site frame, m^2
  double size_m = 0;
};

struct LandmarkTrack {
  int roi_class = 0;
  std::vector<LandmarkObservation> observations;  // in the order they were added
  Eigen::Vector3d Mean() const;
  int FramesSeen() const;  // distinct frames: two ROIs of one frame merged are one sighting
};

// 4.3: adds the observation to the nearest landmark of its class whose mean lies within the gate
// (max(merge_radius_m, half the larger of the observation's and the landmark's first size)),
// else starts a new landmark. Returns the landmark's index.
int MergeObservation(std::vector<LandmarkTrack>& landmarks, int roi_class, const LandmarkObservation& observation,
                     double merge_radius_m);

// A landmark's position and the covariance of its mean: the observations' covariances averaged
// and divided by n, plus their scatter about the mean divided by n (n - 1); the mean size.
struct LandmarkEstimate {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double size_m = 0;
};
LandmarkEstimate EstimateLandmark(const LandmarkTrack& landmark);

}  // namespace rovernav::roi
