#include "eval/truth_depth.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "core/error.h"
#include "geometry/cahv_rectify.h"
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

namespace {

// The truth at a sub-pixel position: bilinear when the four posts agree within 2 % (a surface),
// else the nearest post (an occluding edge, where blending would invent a depth).
double SampleDepth(const cv::Mat& depth_m, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= depth_m.cols || v0 + 1 >= depth_m.rows) {
    const int un = static_cast<int>(std::lround(u)), vn = static_cast<int>(std::lround(v));
    if (un < 0 || vn < 0 || un >= depth_m.cols || vn >= depth_m.rows) return 0;
    return depth_m.at<float>(vn, un);
  }
  const double a = u - u0, b = v - v0;
  const double d00 = depth_m.at<float>(v0, u0), d10 = depth_m.at<float>(v0, u0 + 1);
  const double d01 = depth_m.at<float>(v0 + 1, u0), d11 = depth_m.at<float>(v0 + 1, u0 + 1);
  const double lo = std::min({d00, d10, d01, d11}), hi = std::max({d00, d10, d01, d11});
  if (lo > 0 && hi <= 1.02 * lo) return (1 - b) * ((1 - a) * d00 + a * d10) + b * ((1 - a) * d01 + a * d11);
  const double nearest[2][2] = {{d00, d10}, {d01, d11}};
  return nearest[b >= 0.5][a >= 0.5];
}

}  // namespace

cv::Mat RectifiedTruthDepth(const cv::Mat& truth_depth_m, const StereoRig& rig) {
  if (!rig.left_model || !rig.right_model) return truth_depth_m;
  const CahvModel& original = *rig.left_model;
  if (truth_depth_m.cols != original.width || truth_depth_m.rows != original.height) {
    throw InputError("truth depth is " + std::to_string(truth_depth_m.cols) + "x" + std::to_string(truth_depth_m.rows) +
                     " but rig '" + rig.name + "' left camera model is " + std::to_string(original.width) + "x" +
                     std::to_string(original.height));
  }
  const RectifiedCahvPair pair = LinearizeStereoPair(original, *rig.right_model);
  const RemapMaps maps = BuildRemapMaps(original, pair.left, pair.range_m);
  const CahvCamera camera(original);
  const Eigen::Vector3d axis = camera.model().A.normalized();
  const Rigid3d T_left_body = rig.T_body_left.inverse();
  cv::Mat rectified(maps.map_x.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < rectified.rows; ++y) {
    for (int x = 0; x < rectified.cols; ++x) {
      const double u = maps.map_x.at<float>(y, x), v = maps.map_y.at<float>(y, x);
      if (u < 0) continue;
      const double along_axis_m = SampleDepth(truth_depth_m, u, v);
      if (!(along_axis_m > 0)) continue;
      // The original pixel's ray, scaled to the truth's distance along A.
      const PixelRay ray = camera.Ray(Eigen::Vector2d(u, v));
      const double step = ray.direction.dot(axis);
      if (!(step > 0)) continue;
      const double s = (along_axis_m - (ray.origin - original.C).dot(axis)) / step;
      const Eigen::Vector3d p_left = T_left_body * (ray.origin + s * ray.direction);
      rectified.at<float>(y, x) = static_cast<float>(p_left.z());
    }
  }
  return rectified;
}

}  // namespace rovernav::eval
