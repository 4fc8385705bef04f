#pragma once
// The plane the ground-parallel sweep is parallel to, fitted to the terrain in view. The rover's
// attitude gives the plane it stands on (000_a9c6031ef00979ae.txt section 3.1's ground-parallel
// sweep), but facing a slope or a rise the terrain ahead leaves that plane: its heights climb out
// of the swept range, or cross many planes under one window. A coarse fronto-parallel sweep
// (quarter resolution, every depth) gives points; RANSAC finds their dominant plane.
#include <opencv2/core.hpp>

#include <optional>
#include <string>

#include "geometry/stereo_rig.h"
#include "stereo/space_sweep.h"

namespace rovernav::stereo {

struct GroundFitOptions {
  int pyramid_level = 2;       // the coarse sweep's resolution (2: a quarter)
  int num_planes = 48;         // fronto-parallel planes, even disparity steps
  double min_depth_m = 0.5, max_depth_m = 10.0;
  int window_size = 9;
  double max_range_m = 4.0;    // points up to this depth (the mapped region)
  double inlier_m = 0.05;      // RANSAC: distance to the plane of an inlier
  int iterations = 200;
  double max_tilt_deg = 35;    // the fitted plane's normal within this of the attitude's up
  double min_inlier_share = 0.3;  // of the points, else no fit
  int min_points = 200;

  std::string Validate() const;  // empty when valid
};

struct GroundFit {
  GroundPlane plane;           // in the left camera frame
  int points = 0, inliers = 0;
  double tilt_deg = 0;         // between the fitted up and the attitude's
  // Heights above the fitted plane of the coarse points (all, inliers or not): the 2nd and 98th
  // percentiles, so that a sweep can cover terrain that leaves the plane (the foot of a slope).
  double low_height_m = 0, high_height_m = 0;
};

// left, right: the pair as SpaceSweep::Run takes it. attitude: the plane from the rover's pose,
// whose up orients the fit (the camera lies on the up side) and bounds its tilt. Empty when the
// coarse sweep gives too few points or no plane holds enough of them within max_tilt_deg.
// Deterministic (geometry/ransac.h with a fixed seed).
std::optional<GroundFit> FitGroundPlane(const cv::Mat& left, const cv::Mat& right, const StereoRig& rig,
                                        const GroundPlane& attitude, const GroundFitOptions& options = {});

// base with its ground-parallel planes on the fitted plane, the swept heights widened to the
// terrain in view (the fit's percentiles, 5 cm beyond) and kept below 0.9 of the camera's height
// (a plane through the camera centre images to a line).
SweepOptions WithFittedGround(const SweepOptions& base, const GroundFit& fit);

}  // namespace rovernav::stereo
