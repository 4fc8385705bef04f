#include "stereo/space_sweep.h"

#include <cmath>
#include <exception>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "core/error.h"
#include "stereo/sub_plane.h"
#include "stereo/sweep_kernel.h"

namespace rovernav::stereo {
namespace {

bool HasDistortion(const PinholeIntrinsics& in) {
  for (double d : in.distortion) {
    if (d != 0) return true;
  }
  return false;
}

// 8-bit image -> undistorted, pyramid-reduced grey image of integers centred on 0 (the kernel's
// sums stay exact in float).
cv::Mat Prepare(const cv::Mat& image, const PinholeIntrinsics& in, int level, const char* which) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw InputError(std::string("space sweep: ") + which + " image must be 8-bit grey or BGR");
  }
  if (image.cols != in.width || image.rows != in.height) {
    throw InputError(std::string("space sweep: ") + which + " image is " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) + " but the rig says " + std::to_string(in.width) + "x" +
                     std::to_string(in.height));
  }
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  cv::Mat out;
  if (!HasDistortion(in) && level == 0) {
    grey.convertTo(out, CV_32F, 1.0, -128.0);
    return out;
  }
  cv::Mat f;
  grey.convertTo(f, CV_32F);
  if (HasDistortion(in)) {
    cv::Mat K, D, map_x, map_y, undistorted;
    cv::eigen2cv(in.K(), K);
    D = cv::Mat(1, 5, CV_64F, const_cast<double*>(in.distortion.data())).clone();
    cv::initUndistortRectifyMap(K, D, cv::Mat(), K, f.size(), CV_32FC1, map_x, map_y);
    cv::remap(f, undistorted, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    f = undistorted;
  }
  for (int i = 0; i < level; ++i) {
    cv::Mat down;
    cv::pyrDown(f, down);
    f = down;
  }
  cv::Mat rounded;
  f.convertTo(rounded, CV_16S);  // rounds to the nearest integer
  rounded.convertTo(out, CV_32F, 1.0, -128.0);
  return out;
}

}  // namespace

std::string SweepOptions::Validate() const {
  if (num_planes < 2 || num_planes > 4096) return "num_planes must be in [2, 4096]";
  if (window_size < 1 || window_size > 31 || window_size % 2 == 0) return "window_size must be odd, 1..31";
  if (pyramid_level < 0 || pyramid_level > 6) return "pyramid_level must be in [0, 6]";
  if (max_cost < 1 || max_cost > 4096) return "max_cost must be in [1, 4096]";
  if (p1 < 0 || p2 < p1) return "SGM penalties need 0 <= p1 <= p2";
  if (aggregation_paths != 5 && aggregation_paths != 8) return "aggregation_paths must be 5 or 8";
  // The paths, of at most max_cost + p2 each, are summed in 16 bits (sweep_kernel.cpp).
  if (aggregation_paths * (max_cost + p2) > 32767 || p1 > 16000) {
    return "max_cost + p2 must not exceed " + std::to_string(32767 / aggregation_paths);
  }
  if (!(uniqueness_ratio >= 0 && uniqueness_ratio < 1)) return "uniqueness_ratio must be in [0, 1)";
  if (!(min_texture_std >= 0)) return "min_texture_std must be >= 0";
  if (!(left_right_max_planes > 0)) return "left_right_max_planes must be positive";
  if (!(occlusion_max_planes >= 0)) return "occlusion_max_planes must be >= 0";
  if (!(refine_step_px == 0 || (refine_step_px >= 0.05 && refine_step_px <= 10))) {
    return "refine_step_px must be 0 (off) or in [0.05, 10]";
  }
  if (refine_window_size < 0 || refine_window_size > 31 || (refine_window_size > 0 && refine_window_size % 2 == 0)) {
    return "refine_window_size must be 0 (window_size) or odd, 1..31";
  }
  if (!(min_refined_zncc >= -1 && min_refined_zncc <= 1)) return "min_refined_zncc must be in [-1, 1]";
  if (speckle_max_px < 0) return "speckle_max_px must be >= 0";
  if (fill_max_px < 0 || fill_max_px > 10000) return "fill_max_px must be in [0, 10000]";
  if (fill_min_directions < 1 || fill_min_directions > 8) return "fill_min_directions must be in [1, 8]";
  if (!(fill_max_spread_planes >= 0)) return "fill_max_spread_planes must be >= 0";
  if (median_px != 0 && median_px != 3 && median_px != 5) return "median_px must be 0, 3 or 5";
  if (median_passes < 1 || median_passes > 10) return "median_passes must be in [1, 10]";
  if (!(speckle_max_diff_planes > 0)) return "speckle_max_diff_planes must be positive";
  if (family == PlaneFamily::kFrontoParallel) {
    if (!(min_depth_m > 0 && max_depth_m > min_depth_m && std::isfinite(max_depth_m))) {
      return "fronto-parallel planes need 0 < min_depth_m < max_depth_m";
    }
  } else {
    if (!(ground.up_left.norm() > 0.5 && ground.up_left.norm() < 1.5)) return "ground.up_left must be a unit vector";
    if (!(ground.camera_height_m > 0)) return "ground.camera_height_m must be positive";
    if (!(min_height_m < max_height_m && max_height_m < ground.camera_height_m)) {
      return "ground-parallel planes need min_height_m < max_height_m < ground.camera_height_m";
    }
  }
  return {};
}

SpaceSweep::SpaceSweep(SweepOptions options) : options_(std::move(options)) {
  const std::string problem = options_.Validate();
  if (!problem.empty()) throw std::invalid_argument("SweepOptions: " + problem);
}

Eigen::Matrix3d PlaneHomography(const Eigen::Matrix3d& K_left, const Eigen::Matrix3d& K_right,
                                const Rigid3d& T_right_left, const Eigen::Vector3d& normal_left,
                                double distance_m) {
  const Eigen::Matrix3d R = T_right_left.linear();
  const Eigen::Vector3d t = T_right_left.translation();
  return K_right * (R + t * normal_left.transpose() / distance_m) * K_left.inverse();
}

PinholeIntrinsics IntrinsicsAtLevel(const PinholeIntrinsics& intrinsics, int level) {
  PinholeIntrinsics out = intrinsics;
  for (int i = 0; i < level; ++i) {  // cv::pyrDown keeps source pixel 2i as target pixel i
    out.width = (out.width + 1) / 2;
    out.height = (out.height + 1) / 2;
    out.fx /= 2, out.fy /= 2, out.cx /= 2, out.cy /= 2;
  }
  out.distortion = {};
  return out;
}

namespace {

// Planes n . p = D_t with 1 / D_t = s_far + t s_step (t the sub-plane index): pixel (x, y) meets
// plane t at depth z = 1 / ((s_far + t s_step) (n . r)), r = K^-1 (x, y, 1); a ray with n . r <= 0
// never meets the family.
struct PlaneDepth {
  PlaneDepth(const PinholeIntrinsics& camera, const Eigen::Vector3d& normal_left, double s_far, double s_step)
      : a(camera.K().inverse().transpose() * normal_left), s_far(s_far), s_step(s_step) {}
  explicit PlaneDepth(const DepthResult& r)  // from a result's plane distances
      : PlaneDepth(r.camera, r.plane_normal_left, 1.0 / r.plane_distance_m.front(),
                   (1.0 / r.plane_distance_m.back() - 1.0 / r.plane_distance_m.front()) /
                       static_cast<double>(r.plane_distance_m.size() - 1)) {}
  double NDotRay(int x, int y) const { return a.x() * x + a.y() * y + a.z(); }
  bool Meets(int x, int y) const { return NDotRay(x, y) > 1e-9; }
  float Depth(int x, int y, float plane) const {
    return static_cast<float>(1.0 / ((s_far + plane * s_step) * NDotRay(x, y)));
  }
  Eigen::Vector3d a;  // n . r = a . (x, y, 1)
  double s_far, s_step;
};

// One sweep with the left camera as reference; reason gets internal::Reason per pixel.
DepthResult SweepOnce(const cv::Mat& left, const cv::Mat& right, const StereoRig& rig, const SweepOptions& o,
                      cv::Mat* reason) {
  const cv::Mat L = Prepare(left, rig.left, o.pyramid_level, "left");
  const cv::Mat R = Prepare(right, rig.right, o.pyramid_level, "right");
  if (L.size() != R.size()) throw InputError("space sweep: left and right images differ in size");
  if (L.cols < o.window_size || L.rows < o.window_size) {
    throw InputError("space sweep: image smaller than the window at pyramid level " +
                     std::to_string(o.pyramid_level));
  }

  DepthResult result;
  result.camera = IntrinsicsAtLevel(rig.left, o.pyramid_level);
  const PinholeIntrinsics right_camera = IntrinsicsAtLevel(rig.right, o.pyramid_level);
  const Eigen::Matrix3d K_left = result.camera.K(), K_right = right_camera.K();

  // Plane k: normal . p = D_k with 1 / D_k evenly spaced, far to near (section 3.1; Gallup's
  // spacing of equal disparity steps).
  double near_m, far_m;
  if (o.family == PlaneFamily::kFrontoParallel) {
    result.plane_normal_left = Eigen::Vector3d::UnitZ();
    near_m = o.min_depth_m, far_m = o.max_depth_m;
  } else {
    result.plane_normal_left = -o.ground.up_left.normalized();
    near_m = o.ground.camera_height_m - o.max_height_m;
    far_m = o.ground.camera_height_m - o.min_height_m;
  }
  const int K = o.num_planes;
  const double s_far = 1.0 / far_m, s_step = (1.0 / near_m - s_far) / (K - 1);
  std::vector<Eigen::Matrix3d> H(K);
  for (int k = 0; k < K; ++k) {
    result.plane_distance_m.push_back(1.0 / (s_far + k * s_step));
    H[k] = PlaneHomography(K_left, K_right, rig.T_right_left, result.plane_normal_left,
                           result.plane_distance_m.back());
  }

  internal::KernelParams params;
  params.window_size = o.window_size;
  params.zncc = o.cost == CostKind::kZncc;
  params.max_cost = o.max_cost;
  params.aggregate = o.aggregate;
  params.p1 = o.p1;
  params.p2 = o.p2;
  params.paths = o.aggregation_paths;
  params.uniqueness_ratio = o.uniqueness_ratio;
  params.min_texture_std = o.min_texture_std;
  params.fill_unobserved = o.fill_unobserved;
  internal::KernelOutput k_out = internal::RunSweepKernel(L, R, H, params);
  if (o.refine_step_px > 0) {
    internal::RefineParams refine;
    refine.window_size = o.refine_window_size > 0 ? o.refine_window_size : o.window_size;
    refine.step_px = o.refine_step_px;
    refine.min_zncc = o.min_refined_zncc;
    refine.reject_at_edge = o.refine_reject_at_edge;
    const internal::RefineCounts counts =
        internal::RefineSubPlane(L, R, H[0], H[1] - H[0], K, refine, &k_out.plane, &k_out.reason);
    result.invalid_refine = counts.at_edge + counts.low_score;
  }

  SweepWorkload& w = result.workload;
  w.pixel_planes = static_cast<std::int64_t>(L.cols) * L.rows * K;
  w.window_size = o.window_size;
  w.pyramid_level = o.pyramid_level;
  w.width = L.cols, w.height = L.rows, w.num_planes = K;
  w.aggregated = o.aggregate;
  w.rectified_fast_path = k_out.fast_path;

  // Depth along each pixel's ray: z = D / (n . r) with r = K^-1 (x, y, 1).
  const float nan = std::numeric_limits<float>::quiet_NaN();
  result.plane = k_out.plane;
  result.confidence = k_out.confidence;
  result.depth_m.create(L.size(), CV_32F);
  const Eigen::Matrix3d K_inv = K_left.inverse();
  const PlaneDepth plane_depth(result.camera, result.plane_normal_left, s_far, s_step);
  for (int y = 0; y < L.rows; ++y) {
    float* plane = result.plane.ptr<float>(y);
    float* depth = result.depth_m.ptr<float>(y);
    std::uint8_t* reason = k_out.reason.ptr<std::uint8_t>(y);
    for (int x = 0; x < L.cols; ++x) {
      if (!std::isnan(plane[x]) && !plane_depth.Meets(x, y)) {
        plane[x] = nan;
        reason[x] = internal::kUnobserved;
      }
      depth[x] = std::isnan(plane[x]) ? nan : plane_depth.Depth(x, y, plane[x]);
    }
  }

  // Visibility: where several left pixels land on one right pixel, the nearer ones hide the others.
  if (o.occlusion_check) {
    cv::Mat nearest(R.size(), CV_32F, cv::Scalar(-1.f));
    cv::Mat target(L.size(), CV_32SC2, cv::Scalar(-1, -1));
    for (int y = 0; y < L.rows; ++y) {
      for (int x = 0; x < L.cols; ++x) {
        const float z = result.depth_m.at<float>(y, x);
        if (std::isnan(z)) continue;
        const Eigen::Vector3d p_right = rig.T_right_left * (z * (K_inv * Eigen::Vector3d(x, y, 1)));
        if (!(p_right.z() > 0)) continue;
        const Eigen::Vector3d uv = K_right * p_right / p_right.z();
        const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
        if (u < 0 || v < 0 || u >= R.cols || v >= R.rows) continue;
        target.at<cv::Vec2i>(y, x) = {u, v};
        float& best = nearest.at<float>(v, u);
        best = std::max(best, result.plane.at<float>(y, x));
      }
    }
    for (int y = 0; y < L.rows; ++y) {
      for (int x = 0; x < L.cols; ++x) {
        const cv::Vec2i t = target.at<cv::Vec2i>(y, x);
        if (t[0] < 0) continue;
        if (result.plane.at<float>(y, x) <
            nearest.at<float>(t[1], t[0]) - static_cast<float>(o.occlusion_max_planes)) {
          result.plane.at<float>(y, x) = nan;
          result.depth_m.at<float>(y, x) = nan;
          k_out.reason.at<std::uint8_t>(y, x) = internal::kOccluded;
        }
      }
    }
  }

  *reason = k_out.reason;
  return result;
}

// The same sweep with the right camera as reference: the rig reversed, the planes re-expressed.
SweepOptions SwappedOptions(const SweepOptions& o, const StereoRig& rig) {
  SweepOptions s = o;
  s.left_right_check = false;
  s.refine_step_px = 0;  // the check compares within left_right_max_planes: whole planes suffice
  if (o.family == PlaneFamily::kGroundParallel) {
    const Eigen::Vector3d up = o.ground.up_left.normalized();
    const Eigen::Vector3d centre_right = -(rig.T_right_left.linear().transpose() * rig.T_right_left.translation());
    s.ground.up_left = rig.T_right_left.linear() * up;
    s.ground.camera_height_m = o.ground.camera_height_m + up.dot(centre_right);
  }
  return s;
}

}  // namespace

DepthResult SpaceSweep::Run(const cv::Mat& left, const cv::Mat& right, const StereoRig& rig) const {
  if (const std::string problem = rig.Validate(); !problem.empty()) {
    throw InputError("space sweep: rig '" + rig.name + "': " + problem);
  }
  cv::Mat reason_map;
  DepthResult result;
  StereoRig swapped = rig;
  std::swap(swapped.left, swapped.right);
  swapped.T_right_left = rig.T_right_left.inverse();
  swapped.T_body_left = rig.T_body_left * swapped.T_right_left;
  const SweepOptions swapped_options = SwappedOptions(options_, rig);
  const bool both = options_.left_right_check && swapped_options.Validate().empty();
  DepthResult other;
  // The two sweeps are independent: with two threads allowed (cv::getNumThreads()) they run at
  // once, and the result is the same for any thread count.
  {
    std::exception_ptr failure;
    std::thread second;
    auto right_sweep = [&] {
      try {
        cv::Mat unused;
        other = SweepOnce(right, left, swapped, swapped_options, &unused);
      } catch (...) {
        failure = std::current_exception();
      }
    };
    if (both && cv::getNumThreads() > 1) second = std::thread(right_sweep);
    try {
      result = SweepOnce(left, right, rig, options_, &reason_map);
    } catch (...) {
      if (second.joinable()) second.join();
      throw;
    }
    if (second.joinable()) {
      second.join();
    } else if (both) {
      right_sweep();
    }
    if (failure) std::rethrow_exception(failure);
  }

  // Left-right consistency: the right-reference sweep must see the same point (inverse depths
  // within two plane steps), else the pixel is occluded in the right view or mismatched.
  if (both) {
    {
      const Eigen::Matrix3d K_inv = result.camera.K().inverse(), K_right = other.camera.K();
      const double s_step = std::abs(1.0 / result.plane_distance_m.back() - 1.0 / result.plane_distance_m.front()) /
                            (result.plane_distance_m.size() - 1);
      const float nan = std::numeric_limits<float>::quiet_NaN();
      // Each pixel is tested alone: rows in parallel (cv::parallel_for_), the same result.
      cv::parallel_for_(cv::Range(0, result.depth_m.rows), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
          for (int x = 0; x < result.depth_m.cols; ++x) {
            float& z = result.depth_m.at<float>(y, x);
            if (std::isnan(z)) continue;
            const Eigen::Vector3d p_right = rig.T_right_left * (z * (K_inv * Eigen::Vector3d(x, y, 1)));
            bool consistent = false;
            if (p_right.z() > 0) {
              const Eigen::Vector3d uv = K_right * p_right / p_right.z();
              const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
              if (u >= 0 && v >= 0 && u < other.depth_m.cols && v < other.depth_m.rows) {
                const float z_right = other.depth_m.at<float>(v, u);
                consistent = std::isfinite(z_right) && std::abs(1.0 / z_right - 1.0 / p_right.z()) <=
                                                                  options_.left_right_max_planes * s_step;
              }
            }
            if (!consistent) {
              z = nan;
              result.plane.at<float>(y, x) = nan;
              reason_map.at<std::uint8_t>(y, x) = internal::kOccluded;
            }
          }
        }
      });
      result.workload.pixel_planes += other.workload.pixel_planes;
    }
  }

  if (options_.speckle_max_px > 0) {
    result.invalid_speckle = internal::RemoveSpeckles(options_.speckle_max_px, options_.speckle_max_diff_planes,
                                                      &result.plane, &reason_map);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int y = 0; y < result.depth_m.rows; ++y) {
      const float* plane = result.plane.ptr<float>(y);
      float* depth = result.depth_m.ptr<float>(y);
      for (int x = 0; x < result.depth_m.cols; ++x) {
        if (std::isnan(plane[x])) depth[x] = nan;
      }
    }
  }

  for (int y = 0; y < result.depth_m.rows; ++y) {
    const std::uint8_t* reason = reason_map.ptr<std::uint8_t>(y);
    for (int x = 0; x < result.depth_m.cols; ++x) {
      switch (reason[x]) {
        case internal::kValid: ++result.valid_pixels; break;
        case internal::kNoTexture: ++result.invalid_texture; break;
        case internal::kNotUnique: ++result.invalid_unique; break;
        case internal::kUnobserved: ++result.invalid_unobserved; break;
        case internal::kOccluded: ++result.invalid_occluded; break;
      }
    }
  }
  const PlaneDepth plane_depth(result);
  // Hole filling comes after the counts above: they are the checks' verdict, and the filled
  // pixels are counted apart (of the invalid ones).
  if (options_.fill_max_px > 0) {
    cv::Mat fillable(result.plane.size(), CV_8U);
    for (int y = 0; y < fillable.rows; ++y) {
      std::uint8_t* can = fillable.ptr<std::uint8_t>(y);
      for (int x = 0; x < fillable.cols; ++x) can[x] = plane_depth.Meets(x, y) ? 1 : 0;
    }
    internal::FillParams fill;
    fill.max_px = options_.fill_max_px >> options_.pyramid_level;
    fill.min_directions = options_.fill_min_directions;
    fill.max_spread_planes = options_.fill_max_spread_planes;
    result.filled_pixels = internal::FillHoles(fill, fillable, &result.plane, &reason_map).filled;
    // Every pass before keeps depth NaN exactly where the plane is: a filled pixel has a plane
    // and no depth yet.
    for (int y = 0; y < result.depth_m.rows; ++y) {
      const float* plane = result.plane.ptr<float>(y);
      float* depth = result.depth_m.ptr<float>(y);
      float* confidence = result.confidence.ptr<float>(y);
      for (int x = 0; x < result.depth_m.cols; ++x) {
        if (std::isnan(plane[x]) || !std::isnan(depth[x])) continue;
        depth[x] = plane_depth.Depth(x, y, plane[x]);
        confidence[x] = 0.f;
      }
    }
  }
  if (options_.median_px > 0) {
    const cv::Mat before = result.plane.clone();
    internal::MedianFilterPlanes(options_.median_px, options_.median_passes, &result.plane);
    for (int y = 0; y < result.depth_m.rows; ++y) {
      const float* plane = result.plane.ptr<float>(y);
      const float* old = before.ptr<float>(y);
      float* depth = result.depth_m.ptr<float>(y);
      for (int x = 0; x < result.depth_m.cols; ++x) {
        if (plane[x] != old[x] && !std::isnan(plane[x])) depth[x] = plane_depth.Depth(x, y, plane[x]);
      }
    }
  }

  return result;
}

}  // namespace rovernav::stereo
