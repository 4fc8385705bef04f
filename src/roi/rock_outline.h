#pragma once
// Rock outlines grown from rock ROIs (not in 002_cc4ba08b552528cf.txt, whose rover ROIs are
// Hessian, entropy and saliency spots on a rock's texture, not its outline; docs/accuracy.md
// "Real images"). Each group of nearby rock ROIs seeds OpenCV's GrabCut in a window around it:
// the ROI pixels are probable rock, the rest of the window probable ground, and GrabCut's colour
// models and its smoothness term move the boundary to the rock's edge.
#include <opencv2/core.hpp>
#include <string>

namespace rovernav::roi {

struct RockOutlineOptions {
  // Chosen on marsdata-v2 (docs/accuracy.md "Real images"): the outline IoU is 0.48-0.54 for
  // merge 3-16 px, grow 0.5-3 and a minimum of 8-24 px, so the four images barely tune it.
  int merge_px = 8;       // rock ROIs within this many pixels of each other seed one window
  double grow = 1.0;      // the window: the group's box grown by this share of its size on each side ...
  int min_grow_px = 16;   // ... and by at least this many pixels (small seeds on a big rock)
  int iterations = 4;     // GrabCut iterations per window
  double max_window_share = 0.8;  // an outline over more of its window is retried in a wider one

  std::string Validate() const;  // empty when valid
};

// bgr8: CV_8UC3; seeds8: CV_8U of its size, non-zero on rock ROI pixels. Returns CV_8U, 255 on
// the outlined rock pixels (the seeds where GrabCut cannot run, e.g. a window without ground).
cv::Mat OutlineRocks(const cv::Mat& bgr8, const cv::Mat& seeds8, const RockOutlineOptions& options);

}  // namespace rovernav::roi
