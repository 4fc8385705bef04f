#include "eval/map_eval.h"

#include <algorithm>
#include <cmath>

#include "core/robust_stats.h"

namespace rovernav::eval {

MapScorer::MapScorer(double max_range_m)
    : max_range_m_(max_range_m),
      bins_(static_cast<int>(std::ceil(max_range_m / kBinM))),
      bin_sum_(static_cast<std::size_t>(bins_), 0.0),
      bin_count_(static_cast<std::size_t>(bins_), 0) {}

void MapScorer::AddFrame(const PinholeIntrinsics& camera, const std::vector<float>& depth_m,
                         const cv::Mat& truth, const cv::Mat& visible) {
  ++frames_;
  CV_Assert(visible.empty() || (visible.type() == CV_8U && visible.size() == truth.size()));
  if (visible.empty()) every_frame_has_visibility_ = false;
  const double scale = static_cast<double>(truth.cols) / camera.width;  // pyramid level
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      // The level's pixel centre in full-resolution pixels (pyrDown keeps centres at 2u + 0.5).
      const int tu = std::clamp(static_cast<int>((u + 0.5) * scale), 0, truth.cols - 1);
      const int tv = std::clamp(static_cast<int>((v + 0.5) * scale), 0, truth.rows - 1);
      const float z_truth = truth.at<float>(tv, tu);
      if (!std::isfinite(z_truth) || z_truth <= 0 || z_truth > max_range_m_) continue;
      ++truth_in_range_;
      const bool seen_by_both = !visible.empty() && visible.at<std::uint8_t>(tv, tu) != 0;
      visible_in_range_ += seen_by_both;
      const float z = depth_m[static_cast<std::size_t>(v) * camera.width + u];
      if (!std::isfinite(z)) continue;
      ++matched_;
      matched_visible_ += seen_by_both;
      const double x_n = (u - camera.cx) / camera.fx;
      const double y_n = (v - camera.cy) / camera.fy;
      const double signed_error_m = (z - z_truth) * std::sqrt(x_n * x_n + y_n * y_n + 1.0);  // along the ray
      const double error_m = std::abs(signed_error_m);
      signed_sum_m_ += signed_error_m;
      errors_.push_back(static_cast<float>(error_m));
      const int bin = std::min(bins_ - 1, static_cast<int>(z_truth / kBinM));
      bin_sum_[bin] += error_m;
      ++bin_count_[bin];
    }
  }
}

MapEvaluation MapScorer::Result() const {
  MapEvaluation e;
  e.frames = frames_;
  e.points = static_cast<long long>(errors_.size());
  e.completeness = truth_in_range_ > 0 ? static_cast<double>(matched_) / truth_in_range_ : 0;
  e.completeness_visible = !every_frame_has_visibility_ || frames_ == 0 ? std::nan("")
                           : visible_in_range_ > 0 ? static_cast<double>(matched_visible_) / visible_in_range_
                                                   : 0;
  if (!errors_.empty()) {
    std::vector<float> errors = errors_;
    double sum = 0;
    long long over = 0;
    for (float err : errors) {
      sum += err;
      over += err > 0.02;
    }
    e.mean_error_m = sum / errors.size();
    e.pct_over_2cm = 100.0 * over / errors.size();
    e.mean_signed_error_m = signed_sum_m_ / errors.size();
    e.p90_error_m = QuantileInPlace(errors, 0.9, QuantileRank::kUpper);
    e.median_error_m = MedianInPlace(errors);
  }
  for (int b = 0; b < bins_; ++b) e.bins_m.push_back(bin_count_[b] ? bin_sum_[b] / bin_count_[b] : std::nan(""));
  return e;
}

}  // namespace rovernav::eval
