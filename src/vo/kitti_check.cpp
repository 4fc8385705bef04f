#include "vo/kitti_check.h"

#include <chrono>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace rovernav::vo {

StereoOdometryOptions KittiOptions() {
  StereoOdometryOptions options;
  // Tuned on frames 0-50 of sequence 06 (0.78 %; depth 30 m: 0.84 %, 40 m: 0.87 %).
  options.selection.max_corners = 2000;  // 1241x376 holds 2.4 times the pixels of 512x384
  options.max_disparity_px = 200;
  options.temporal_radius_no_prior_px = 250;
  options.max_depth_m = 35;              // 1 px of disparity error at 35 m is 3.3 m of depth
  options.motion.huber_px = 0.5;
  return options;
}

KittiCheck RunKittiCheck(const io::KittiSequence& sequence, const StereoOdometryOptions& options) {
  KittiCheck check;
  StereoOdometry odometry(sequence.rig, options);
  double total_ms = 0;
  check.min_inliers = 1 << 30;
  for (std::size_t i = 0; i < sequence.left_paths.size(); ++i) {
    const cv::Mat left = cv::imread(sequence.left_paths[i], cv::IMREAD_GRAYSCALE);
    const cv::Mat right = cv::imread(sequence.right_paths[i], cv::IMREAD_GRAYSCALE);
    if (left.empty() || right.empty()) throw InputError(sequence.left_paths[i] + ": cannot decode the pair");
    const auto start = std::chrono::steady_clock::now();
    const FrameResult result = odometry.ProcessFrame(left, right, 0.1 * static_cast<double>(i));
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (i > 0) {
      check.min_inliers = std::min(check.min_inliers, result.inliers);
      check.lost_frames += !result.motion_valid;
    }
    check.T_first_left.push_back(result.T_site_body);  // identity initial pose and mounting
  }
  check.frames = static_cast<int>(sequence.left_paths.size());
  check.mean_ms_per_frame = total_ms / std::max(1, check.frames);
  const auto& truth = sequence.T_first_left_truth;
  const std::size_t n = std::min(truth.size(), check.T_first_left.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) check.distance_m += (truth[i].translation() - truth[i - 1].translation()).norm();
    const double error = (truth[i].translation() - check.T_first_left[i].translation()).norm();
    check.max_error_m = std::max(check.max_error_m, error);
    if (i + 1 == n) {
      check.final_error_m = error;
      check.final_rotation_error_deg = RotationAngleDeg(truth[i].linear().transpose() * check.T_first_left[i].linear());
    }
  }
  check.final_error_pct = check.distance_m > 0 ? 100 * check.final_error_m / check.distance_m : 0;
  return check;
}

}  // namespace rovernav::vo
