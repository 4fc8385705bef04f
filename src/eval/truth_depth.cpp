#include "eval/truth_depth.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "geometry/cahv_rectify.h"
#include "geometry/camera.h"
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
      if (frame.contains("depth_right")) {
        depth_right_by_time_[frame["timestamp_s"].get<double>()] = frame["depth_right"].get<std::string>();
      }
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

cv::Mat TruthDepthMaps::LoadRightAt(double timestamp_s) const {
  const auto it = depth_right_by_time_.find(timestamp_s);
  if (it == depth_right_by_time_.end()) return {};
  const std::filesystem::path path = truth_dir_ / it->second;
  const cv::Mat depth_m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (depth_m.empty() || depth_m.type() != CV_32F)
    throw InputError(path.string() + ": not a float32 depth TIFF");
  return depth_m;
}

cv::Mat VisibleInBothViews(const StereoRig& rig, const cv::Mat& truth_left_m, const cv::Mat& truth_right_m) {
  if (truth_left_m.cols != rig.left.width || truth_left_m.rows != rig.left.height ||
      truth_right_m.cols != rig.right.width || truth_right_m.rows != rig.right.height) {
    throw InputError("rig '" + rig.name + "': truth depth maps are not of the cameras' sizes");
  }
  const PinholeCamera left(rig.left), right(rig.right);
  cv::Mat visible(truth_left_m.size(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < truth_left_m.rows; ++v) {
    for (int u = 0; u < truth_left_m.cols; ++u) {
      const float z = truth_left_m.at<float>(v, u);
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d ray = left.Unproject(Eigen::Vector2d(u, v));
      const Eigen::Vector3d p_right = rig.T_right_left * (ray * (z / ray.z()));
      const std::optional<Eigen::Vector2d> uv = right.Project(p_right);
      if (!uv) continue;
      const int ur = static_cast<int>(std::lround(uv->x())), vr = static_cast<int>(std::lround(uv->y()));
      if (ur < 0 || vr < 0 || ur >= truth_right_m.cols || vr >= truth_right_m.rows) continue;
      const float z_right = truth_right_m.at<float>(vr, ur);
      if (z_right > 0 && std::abs(z_right - p_right.z()) <= 0.02 * p_right.z())
        visible.at<std::uint8_t>(v, u) = 1;
    }
  }
  return visible;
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

RectifiedTruthDepth::RectifiedTruthDepth(const StereoRig& rig) : rig_name_(rig.name) {
  if (!rig.left_model || !rig.right_model) return;
  const CahvModel& original = *rig.left_model;
  original_width_ = original.width;
  original_height_ = original.height;
  const RectifiedCahvPair pair = LinearizeStereoPair(original, *rig.right_model);
  RemapMaps maps = BuildRemapMaps(original, pair.left, pair.range_m);
  map_x_ = std::move(maps.map_x);
  map_y_ = std::move(maps.map_y);
  const CahvCamera camera(original);
  const Eigen::Vector3d axis = camera.model().A.normalized();
  const Rigid3d T_left_body = rig.T_body_left.inverse();
  offset_m_ = cv::Mat(map_x_.size(), CV_64F, cv::Scalar(0));
  scale_ = cv::Mat(map_x_.size(), CV_64F, cv::Scalar(0));
  for (int y = 0; y < map_x_.rows; ++y) {
    for (int x = 0; x < map_x_.cols; ++x) {
      const double u = map_x_.at<float>(y, x), v = map_y_.at<float>(y, x);
      if (u < 0) continue;
      // The original pixel's ray origin + s * direction reaches d along A at
      // s = (d - (origin - C).A) / direction.A; its z in the rectified left frame is then linear in d.
      const PixelRay ray = camera.Ray(Eigen::Vector2d(u, v));
      const double step = ray.direction.dot(axis);
      if (!(step > 0)) continue;
      const Eigen::Vector3d origin_left = T_left_body * ray.origin;
      const Eigen::Vector3d direction_left = T_left_body.linear() * ray.direction;
      scale_.at<double>(y, x) = direction_left.z() / step;
      offset_m_.at<double>(y, x) = origin_left.z() - (ray.origin - original.C).dot(axis) * scale_.at<double>(y, x);
    }
  }
}

cv::Mat RectifiedTruthDepth::Of(const cv::Mat& truth_depth_m) const {
  if (map_x_.empty()) return truth_depth_m;
  if (truth_depth_m.cols != original_width_ || truth_depth_m.rows != original_height_) {
    throw InputError("truth depth is " + std::to_string(truth_depth_m.cols) + "x" + std::to_string(truth_depth_m.rows) +
                     " but rig '" + rig_name_ + "' left camera model is " + std::to_string(original_width_) + "x" +
                     std::to_string(original_height_));
  }
  cv::Mat rectified(map_x_.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < rectified.rows; ++y) {
    for (int x = 0; x < rectified.cols; ++x) {
      const double scale = scale_.at<double>(y, x);
      if (scale == 0) continue;
      const double along_axis_m = SampleDepth(truth_depth_m, map_x_.at<float>(y, x), map_y_.at<float>(y, x));
      if (!(along_axis_m > 0)) continue;
      rectified.at<float>(y, x) = static_cast<float>(offset_m_.at<double>(y, x) + scale * along_axis_m);
    }
  }
  return rectified;
}

}  // namespace rovernav::eval
