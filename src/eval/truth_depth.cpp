#include "eval/truth_depth.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "sim/truth_layout.h"

namespace rovernav::eval {

TruthDepthMaps::TruthDepthMaps(const std::filesystem::path& truth_dir, const std::string& rig)
    : truth_dir_(truth_dir), index_path_(truth_dir / sim::kTruthIndex), rig_(rig) {
  nlohmann::json index;
  try {
    index = nlohmann::json::parse(ReadFileText(index_path_));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(index_path_.string() + ": not valid JSON (" + e.what() + ")");
  }
  for (const auto& frame : index.value("frames", nlohmann::json::array())) {
    if (frame.value("rig", "") == rig && frame.contains("depth_left")) {
      depth_by_time_[frame["timestamp_s"].get<double>()] = frame["depth_left"].get<std::string>();
    }
  }
}

std::filesystem::path TruthDepthMaps::PathAt(double timestamp_s) const {
  const auto it = depth_by_time_.find(timestamp_s);
  if (it == depth_by_time_.end()) {
    throw InputError(index_path_.string() + ": no truth depth for rig '" + rig_ + "' at timestamp_s " +
                     std::to_string(timestamp_s));
  }
  return truth_dir_ / it->second;
}

cv::Mat TruthDepthMaps::LoadAt(double timestamp_s) const {
  const std::filesystem::path path = PathAt(timestamp_s);
  const cv::Mat depth_m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (depth_m.empty() || depth_m.type() != CV_32F) throw InputError(path.string() + ": not a float32 depth TIFF");
  return depth_m;
}

}  // namespace rovernav::eval
