#pragma once
// Anytime space sweep (000_a9c6031ef00979ae.txt section 3.1): "its computational complexity can be
// directly modulated with respect to the precision of the obtained depth map, both regarding pixel
// resolution as well as depth precision". A time budget picks the pyramid level and plane count.
#include <opencv2/core.hpp>

#include <string>

#include "stereo/space_sweep.h"

namespace rovernav::stereo {

struct AnytimeModel {
  // Seconds per evaluated (pixel, plane) on one core: cost, 5-path aggregation and WTA, each sweep
  // (the left-right check's second sweep counts again). Measured by tests/bench/stereo_bench.cpp
  // ("without refinement and speckles": the map pass's two ground-parallel sweeps of 160 planes on a
  // 1024x1024 pair with the map's 17 px window, clang Release, one thread, AVX-512 plane warp,
  // 2026-12-25, the middle of five runs' medians: 5.44-5.64e-9).
  double seconds_per_pixel_plane_warped = 5.5e-9;   // unrectified pairs: homography resampling
  double seconds_per_pixel_plane_shifted = 3.0e-9;  // rectified pairs: whole-disparity shifts (older figure)
  bool rectified = false;                           // which of the two applies
  // Raw-ZNCC sub-plane refinement (SweepOptions::refine_step_px > 0) and the post-passes (speckles,
  // hole filling, and the map's ground fit before the sweep), as a factor on the sweeps (the
  // bench's map pass against the same pass without them).
  double refinement_factor = 1.43;  // 1.42-1.44 in the same runs
  int min_planes = 16;                              // never sweep fewer planes than this

  std::string Validate() const;
};

// Predicted one-core time of a sweep with these options on an image of this full-resolution size,
// both sweeps of the left-right check included. With two threads the two sweeps run at once
// (space_sweep.h), so the wall time is lower: the prediction is the conservative bound.
double PredictSweepSeconds(const SweepOptions& options, cv::Size image_size, const AnytimeModel& model = {});

// The finest sweep that fits budget_s: keeps base's plane range and settings, and for pyramid
// level L = 0, 1, ... sweeps base.num_planes / 2^L planes (the same depth precision in pixels of that
// level), taking the first level that fits; at the coarsest level (4) it drops planes down to
// model.min_planes. Throws std::invalid_argument when budget_s <= 0 or base is invalid.
SweepOptions AnytimeOptionsForBudget(double budget_s, cv::Size image_size, const SweepOptions& base = {},
                                     const AnytimeModel& model = {});

}  // namespace rovernav::stereo
