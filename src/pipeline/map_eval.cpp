#include "pipeline/map_eval.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "pipeline/truth_depth.h"
#include "store/map_table.h"

namespace rovernav::pipeline {

MapEvaluation EvaluateMapping(store::Store& store, const MapEvalOptions& options) {
  const TruthDepthMaps truth_depth(options.truth_dir, options.rig);
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const store::RigRecord rig = store.ResolveRig(traverse, options.rig);

  constexpr double kBinM = 0.5;
  const int bins = static_cast<int>(std::ceil(options.max_range_m / kBinM));
  std::vector<double> bin_sum(bins, 0.0);
  std::vector<long long> bin_count(bins, 0);
  std::vector<float> errors;
  long long truth_in_range = 0, matched = 0;
  double signed_sum_m = 0;
  MapEvaluation e;
  for (const store::FrameInfo& info : store.ListFrames(traverse.id, rig.id)) {
    const auto map = store::FindMapFrame(store, info.id);
    if (!map) continue;
    const cv::Mat truth = truth_depth.LoadAt(info.timestamp_s);
    ++e.frames;
    const double scale = static_cast<double>(truth.cols) / map->camera.width;  // pyramid level
    for (int v = 0; v < map->camera.height; ++v) {
      for (int u = 0; u < map->camera.width; ++u) {
        // The level's pixel centre in full-resolution pixels (pyrDown keeps centres at 2u + 0.5).
        const int tu = std::clamp(static_cast<int>((u + 0.5) * scale), 0, truth.cols - 1);
        const int tv = std::clamp(static_cast<int>((v + 0.5) * scale), 0, truth.rows - 1);
        const float z_truth = truth.at<float>(tv, tu);
        if (!std::isfinite(z_truth) || z_truth <= 0 || z_truth > options.max_range_m) continue;
        ++truth_in_range;
        const float z = map->depth_m[static_cast<std::size_t>(v) * map->camera.width + u];
        if (!std::isfinite(z)) continue;
        ++matched;
        const double x_n = (u - map->camera.cx) / map->camera.fx;
        const double y_n = (v - map->camera.cy) / map->camera.fy;
        const double signed_error_m = (z - z_truth) * std::sqrt(x_n * x_n + y_n * y_n + 1.0);  // along the ray
        const double error_m = std::abs(signed_error_m);
        signed_sum_m += signed_error_m;
        errors.push_back(static_cast<float>(error_m));
        const int bin = std::min(bins - 1, static_cast<int>(z_truth / kBinM));
        bin_sum[bin] += error_m;
        ++bin_count[bin];
      }
    }
  }
  if (e.frames == 0) throw InputError(store.db().path() + ": no frame of rig '" + options.rig + "' has a depth map; run rovernav map first");
  e.points = static_cast<long long>(errors.size());
  e.completeness = truth_in_range > 0 ? static_cast<double>(matched) / truth_in_range : 0;
  if (!errors.empty()) {
    double sum = 0;
    long long over = 0;
    for (float err : errors) {
      sum += err;
      over += err > 0.02;
    }
    e.mean_error_m = sum / errors.size();
    e.pct_over_2cm = 100.0 * over / errors.size();
    e.mean_signed_error_m = signed_sum_m / errors.size();
    std::nth_element(errors.begin(), errors.begin() + errors.size() * 9 / 10, errors.end());
    e.p90_error_m = errors[errors.size() * 9 / 10];
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    e.median_error_m = errors[errors.size() / 2];
  }
  for (int b = 0; b < bins; ++b) e.bins_m.push_back(bin_count[b] ? bin_sum[b] / bin_count[b] : std::nan(""));
  return e;
}

}  // namespace rovernav::pipeline
