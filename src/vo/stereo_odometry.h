#pragma once
// SPARTAN's stereo visual odometry (000_a9c6031ef00979ae.txt section 3.2, Figures 2-3): Harris
// corners (FPGA datapath), collected by grid binning / ANMS, upright SIFT, Chi-squared matching
// left-right inside an epipolar band and t -> t+1 in both cameras with circular consistency,
// triangulation, RANSAC + Horn, reprojection refinement and a covariance per step. Keyframes:
// while the image barely moves the reference stays, so a rover standing still does not drift.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "features/corner_selection.h"
#include "features/harris.h"
#include "features/matcher.h"
#include "features/upright_sift.h"
#include "geometry/stereo_rig.h"
#include "geometry/transform.h"
#include "vo/motion_estimation.h"

namespace rovernav::vo {

struct StereoOdometryOptions {
  features::HarrisOptions harris;               // FPGA fixed point by default
  features::CornerSelectionOptions selection;   // grid binning, 1250 per image by default
  features::UprightSiftOptions sift;
  features::MatcherOptions matcher;             // kBruteForce: gated exact; kFlann: whole image
  double epipolar_band_px = 1.5;       // stereo candidates within this distance of the epipolar line
  double min_disparity_px = 0.5;       // u_left - u_right (points beyond ~f*B/0.5 are dropped)
  double max_disparity_px = 160;       // nearest points the stereo matcher looks for
  double max_triangulation_error_px = 1.0;  // mean reprojection error of a stereo point
  double max_depth_m = 80;             // farther stereo points carry little translation
  double temporal_radius_px = 24;      // temporal search window around the predicted position
  double temporal_radius_no_prior_px = 160;  // ... when no motion prior exists (start, after a loss)
  MotionOptions motion;
  double keyframe_min_flow_px = 1.5;   // median inlier image motion below this: keep the keyframe
  std::string Validate() const;        // empty when valid
};

// What the timing emulator needs (section 5.2), per stereo frame, both images.
struct Workload {
  int image_width = 0;
  int image_height = 0;
  std::int64_t pixels_convolved = 0;       // 5 convolution stages per image
  int corners_detected = 0;                // after threshold and NMS, before collection
  int corners_selected = 0;                // after ANMS / binning
  int descriptors_computed = 0;
  std::int64_t pairs_compared_stereo = 0;  // descriptor distances, left-right at t+1
  std::int64_t pairs_compared_temporal_left = 0;
  std::int64_t pairs_compared_temporal_right = 0;
  int ransac_iterations = 0;
  int triangulated_points = 0;
};

struct FrameResult {
  int frame_index = 0;
  double timestamp_s = 0;
  std::vector<features::Corner> keypoints_left, keypoints_right;
  cv::Mat descriptors_left, descriptors_right;  // N x 128 CV_8U, row i for keypoint i
  int stereo_matches = 0;        // left-right matches that triangulated
  int temporal_matches_left = 0;
  int temporal_matches_right = 0;
  int circular_matches = 0;      // correspondences closing the circle (Figure 2)
  int inliers = 0;
  double rms_reprojection_px = 0;
  bool motion_valid = false;     // false on the first frame and when tracking failed
  bool is_keyframe = false;
  int keyframe_index = 0;        // frame the motion was measured from
  // Body frame: p_prev = T_prev_curr * p_curr. Covariance of T_prev_curr * [Exp(w) | v], (w, v).
  Rigid3d T_prev_curr = Rigid3d::Identity();
  Matrix6d covariance_prev_curr = Matrix6d::Zero();
  Rigid3d T_site_body = Rigid3d::Identity();
  Matrix6d covariance_site_body = Matrix6d::Zero();  // right perturbation, accumulated
  Workload workload;
  std::string message;           // what went wrong, when something did
};

class StereoOdometry {
 public:
  // T_site_body0: the traverse's initial pose (frame 0). Throws InputError on invalid options/rig.
  StereoOdometry(const StereoRig& rig, const StereoOdometryOptions& options,
                 const Rigid3d& T_site_body0 = Rigid3d::Identity());

  // left, right: CV_8UC1 (or BGR, converted), the rig's image size. T_prev_curr_body_prior: the
  // rover's own estimate of the body motion since the previous frame (wheel odometry + IMU), when it
  // has one. It predicts where the keyframe's points land (instead of the constant-velocity prior)
  // and is what the trajectory coasts on when tracking is lost: the body can pitch and roll by
  // tens of degrees between frames on rocky ground, which constant velocity cannot follow.
  FrameResult ProcessFrame(const cv::Mat& left, const cv::Mat& right, double timestamp_s,
                           const std::optional<Rigid3d>& T_prev_curr_body_prior = std::nullopt);

  // Sets the motion prior the next frame is predicted with, as the body motion T_prev_curr of the
  // last step (nullopt: none). A resumed run sets it from the stored last frame, which the re-primed
  // tracker may not have seen move.
  void SetMotionPrior(const std::optional<Rigid3d>& T_prev_curr_body);

  const std::vector<Rigid3d>& trajectory() const { return trajectory_; }  // T_site_body per frame

 private:
  struct Frame;
  Frame Extract(const cv::Mat& left, const cv::Mat& right, Workload* workload) const;
  void MatchStereo(Frame* frame, Workload* workload) const;

  StereoRig rig_;
  StereoOdometryOptions options_;
  Rigid3d T_site_body0_;
  Eigen::Matrix3d F_right_left_;  // fundamental matrix (ignoring distortion) for the band
  struct State;
  std::shared_ptr<State> state_;
  std::vector<Rigid3d> trajectory_;
};

}  // namespace rovernav::vo
