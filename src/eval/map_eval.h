#pragma once
// `rovernav eval map`: stored sweep depth maps against the simulator's ground-truth depth
// (truth/truth.json, truth/depth/<rig>/NNNNNN.tif), the metrics of 000's Figure 6.
// pipeline::EvaluateMapping reads the stored maps and hands each frame to a MapScorer.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/camera.h"

namespace rovernav::eval {

struct MapEvaluation {
  int frames = 0;
  double mean_error_m = 0;     // 3D error of points up to max_range_m
  double median_error_m = 0;
  double pct_over_2cm = 0;
  double mean_signed_error_m = 0;  // mean of (range - true range): > 0 too far, a bias when far from 0
  double p90_error_m = 0;          // 90th percentile of the 3D error
  double completeness = 0;     // share of truth pixels within range that have a valid depth
  // The same over the truth pixels within range that the right camera sees too (issue 29); NaN
  // when a frame's truth has no right-view depth (scenes simulated before it, CAHV-family rigs).
  double completeness_visible = 0;
  std::vector<double> bins_m;  // mean error per 0.5 m depth bin up to max_range_m (NaN: empty)
  long long points = 0;
};

struct MapEvalOptions {
  std::string traverse;
  std::string rig;  // empty: the traverse's primary rig
  std::string truth_dir;       // the simulator's truth/ folder
  double max_range_m = 4.0;
};

// Accumulates the errors of depth maps, one frame at a time, against the truth depth.
class MapScorer {
 public:
  explicit MapScorer(double max_range_m);
  // depth_m: camera.height x camera.width, NaN invalid (a pyramid level of the truth's size);
  // truth: the simulator's CV_32F depth of the frame at full resolution. visible: CV_8U of truth's
  // size, nonzero where the right camera sees the truth point (eval::VisibleInBothViews), or empty.
  void AddFrame(const PinholeIntrinsics& camera, const std::vector<float>& depth_m, const cv::Mat& truth,
                const cv::Mat& visible = cv::Mat());
  int frames() const { return frames_; }
  MapEvaluation Result() const;

 private:
  static constexpr double kBinM = 0.5;
  double max_range_m_;
  int bins_;
  int frames_ = 0;
  std::vector<double> bin_sum_;
  std::vector<long long> bin_count_;
  std::vector<float> errors_;
  long long truth_in_range_ = 0, matched_ = 0;
  long long visible_in_range_ = 0, matched_visible_ = 0;
  bool every_frame_has_visibility_ = true;
  double signed_sum_m_ = 0;
};

}  // namespace rovernav::eval
