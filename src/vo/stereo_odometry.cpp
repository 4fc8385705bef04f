#include "vo/stereo_odometry.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/robust_stats.h"
#include "features/keypoint_grid.h"
#include "geometry/camera.h"
#include "geometry/skew.h"

namespace rovernav::vo {
namespace {

constexpr int kGridCellPx = 16;

std::vector<cv::Point2f> Points(const std::vector<features::Corner>& corners) {
  std::vector<cv::Point2f> points;
  points.reserve(corners.size());
  for (const auto& c : corners) points.emplace_back(c.x, c.y);
  return points;
}

cv::Mat Grey(const cv::Mat& image) {
  if (image.type() == CV_8UC1) return image;
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    throw InputError("visual odometry needs 8-bit grey or BGR images");
  }
  return grey;
}

Eigen::Vector2d ToEigen(const cv::Point2f& p) { return {p.x, p.y}; }

double Median(std::vector<double> values) { return values.empty() ? 0 : MedianInPlace(values); }

}  // namespace

struct StereoOdometry::Frame {
  std::vector<features::Corner> left, right;
  std::vector<cv::Point2f> left_points, right_points;
  cv::Mat descriptors_left, descriptors_right;    // CV_8U
  cv::Mat descriptors_left_f, descriptors_right_f;  // CV_32F for the SIMD distance
  std::vector<int> right_of_left;  // stereo partner of each left keypoint, -1 when none
  std::vector<int> left_of_right;
  std::vector<Eigen::Vector3d> p_left;  // triangulated point of each stereo-matched left keypoint
  int stereo_matches = 0;
};

struct StereoOdometry::State {
  int frame_index = 0;
  std::optional<Frame> keyframe;
  int keyframe_index = 0;
  Rigid3d T_site_left_key = Rigid3d::Identity();
  Matrix6d covariance_site_left_key = Matrix6d::Zero();
  Rigid3d T_key_prev = Rigid3d::Identity();           // the previous frame relative to the keyframe
  std::optional<Rigid3d> velocity;                    // left camera T_prev_curr of the last step
  Rigid3d T_site_body_prev = Rigid3d::Identity();
};

std::string StereoOdometryOptions::Validate() const {
  for (const std::string& problem : {harris.Validate(), selection.Validate(), sift.Validate(), matcher.Validate(),
                                     motion.Validate()}) {
    if (!problem.empty()) return problem;
  }
  if (!(epipolar_band_px > 0)) return "epipolar_band_px must be > 0";
  if (!(max_disparity_px > min_disparity_px)) return "max_disparity_px must exceed min_disparity_px";
  if (!(max_triangulation_error_px > 0)) return "max_triangulation_error_px must be > 0";
  if (!(max_depth_m > 0)) return "max_depth_m must be > 0";
  if (!(temporal_radius_px > 0 && temporal_radius_no_prior_px >= temporal_radius_px)) {
    return "temporal radii must be > 0, the one without prior at least the other";
  }
  if (!(keyframe_min_flow_px >= 0)) return "keyframe_min_flow_px must be >= 0";
  return {};
}

StereoOdometry::StereoOdometry(const StereoRig& rig, const StereoOdometryOptions& options, const Rigid3d& T_site_body0)
    : rig_(rig), options_(options), T_site_body0_(T_site_body0), state_(std::make_shared<State>()) {
  if (std::string problem = rig.Validate(); !problem.empty()) throw InputError("stereo rig " + rig.name + ": " + problem);
  if (std::string problem = options.Validate(); !problem.empty()) throw InputError("vo options: " + problem);
  // F = K_r^-T [t]x R K_l^-1 maps a left pixel to its epipolar line in the right image.
  const Eigen::Matrix3d R = rig.T_right_left.linear();
  const Eigen::Vector3d t = rig.T_right_left.translation();
  F_right_left_ = rig.right.K().inverse().transpose() * Skew(t) * R * rig.left.K().inverse();
  state_->T_site_left_key = T_site_body0 * rig.T_body_left;
  state_->T_site_body_prev = T_site_body0;
}

StereoOdometry::Frame StereoOdometry::Extract(const cv::Mat& left, const cv::Mat& right, Workload* workload) const {
  Frame frame;
  features::HarrisWorkload harris;
  const cv::Mat grey_left = Grey(left), grey_right = Grey(right);
  frame.left = features::SelectCorners(features::DetectHarris(grey_left, options_.harris, &harris), grey_left.size(),
                                       options_.selection);
  frame.right = features::SelectCorners(features::DetectHarris(grey_right, options_.harris, &harris),
                                        grey_right.size(), options_.selection);
  frame.left_points = Points(frame.left);
  frame.right_points = Points(frame.right);
  frame.descriptors_left = features::ComputeUprightSift(grey_left, frame.left_points, options_.sift);
  frame.descriptors_right = features::ComputeUprightSift(grey_right, frame.right_points, options_.sift);
  frame.descriptors_left_f = features::DescriptorsToFloat(frame.descriptors_left);
  frame.descriptors_right_f = features::DescriptorsToFloat(frame.descriptors_right);
  workload->image_width = grey_left.cols;
  workload->image_height = grey_left.rows;
  workload->pixels_convolved += harris.pixels_convolved;
  workload->corners_detected += harris.corners_detected;
  workload->corners_selected += static_cast<int>(frame.left.size() + frame.right.size());
  workload->descriptors_computed += frame.descriptors_left.rows + frame.descriptors_right.rows;
  return frame;
}

void StereoOdometry::MatchStereo(Frame* frame, Workload* workload) const {
  const int n_left = static_cast<int>(frame->left_points.size());
  const features::KeypointGrid grid(frame->right_points, {rig_.right.width, rig_.right.height}, kGridCellPx);
  const double band = options_.epipolar_band_px;
  auto in_band = [&](int l, int r) {
    const cv::Point2f& p = frame->left_points[l];
    const cv::Point2f& q = frame->right_points[r];
    const Eigen::Vector3d line = F_right_left_ * Eigen::Vector3d(p.x, p.y, 1);
    const double disparity = p.x - q.x;
    return std::abs(line.dot(Eigen::Vector3d(q.x, q.y, 1))) <= band * line.head<2>().norm() &&
           disparity >= options_.min_disparity_px && disparity <= options_.max_disparity_px;
  };
  features::MatchStats stats;
  std::vector<features::Match> matches;
  if (options_.matcher.type == features::MatcherType::kFlann) {
    matches = features::MatchRatioTest(frame->descriptors_left, frame->descriptors_right, options_.matcher, &stats);
    std::erase_if(matches, [&](const features::Match& m) { return !in_band(m.query, m.train); });
  } else {
    matches = features::MatchGated(
        frame->descriptors_left_f, frame->descriptors_right_f,
        [&](int l, std::vector<int>* candidates) {
          const cv::Point2f& p = frame->left_points[l];
          const Eigen::Vector3d line = F_right_left_ * Eigen::Vector3d(p.x, p.y, 1);
          const float x0 = static_cast<float>(p.x - options_.max_disparity_px);
          const float x1 = static_cast<float>(p.x - options_.min_disparity_px);
          float y0 = 0, y1 = static_cast<float>(rig_.right.height);
          if (std::abs(line.y()) > 1e-9) {  // y on the line at both ends of the disparity range
            const double ya = -(line.x() * x0 + line.z()) / line.y(), yb = -(line.x() * x1 + line.z()) / line.y();
            const double pad = band * line.head<2>().norm() / std::abs(line.y());
            y0 = static_cast<float>(std::min(ya, yb) - pad);
            y1 = static_cast<float>(std::max(ya, yb) + pad);
          }
          grid.QueryBox(x0, y0, x1, y1, candidates);
          std::erase_if(*candidates, [&](int r) { return !in_band(l, r); });
        },
        options_.matcher.ratio, &stats);
  }
  workload->pairs_compared_stereo += stats.pairs_compared;
  // One left keypoint per right keypoint: the closest descriptor wins.
  std::vector<int> best_left(frame->right_points.size(), -1);
  std::vector<float> best_distance(frame->right_points.size(), 0);
  for (const features::Match& m : matches) {
    if (best_left[m.train] < 0 || m.distance < best_distance[m.train]) {
      best_left[m.train] = m.query;
      best_distance[m.train] = static_cast<float>(m.distance);
    }
  }
  frame->right_of_left.assign(n_left, -1);
  frame->left_of_right.assign(frame->right_points.size(), -1);
  frame->p_left.assign(n_left, Eigen::Vector3d::Zero());
  for (int r = 0; r < static_cast<int>(best_left.size()); ++r) {
    const int l = best_left[r];
    if (l < 0) continue;
    ++workload->triangulated_points;
    const auto point = Triangulate(rig_, ToEigen(frame->left_points[l]), ToEigen(frame->right_points[r]));
    if (!point || point->reprojection_error_px > options_.max_triangulation_error_px ||
        point->p_left.z() > options_.max_depth_m) {
      continue;
    }
    frame->right_of_left[l] = r;
    frame->left_of_right[r] = l;
    frame->p_left[l] = point->p_left;
    ++frame->stereo_matches;
  }
}

void StereoOdometry::SetMotionPrior(const std::optional<Rigid3d>& T_prev_curr_body) {
  if (!T_prev_curr_body) {
    state_->velocity.reset();
    return;
  }
  // The prior is kept in the left camera: T_prev_curr_left = T_body_left^-1 T_prev_curr_body T_body_left.
  state_->velocity = rig_.T_body_left.inverse() * *T_prev_curr_body * rig_.T_body_left;
}

FrameResult StereoOdometry::ProcessFrame(const cv::Mat& left, const cv::Mat& right, double timestamp_s,
                                         const std::optional<Rigid3d>& T_prev_curr_body_prior) {
  if (left.cols != rig_.left.width || left.rows != rig_.left.height || right.cols != rig_.right.width ||
      right.rows != rig_.right.height) {
    throw InputError("image size differs from the rig calibration of " + rig_.name);
  }
  State& state = *state_;
  FrameResult result;
  result.frame_index = state.frame_index++;
  result.timestamp_s = timestamp_s;
  Frame frame = Extract(left, right, &result.workload);
  MatchStereo(&frame, &result.workload);
  result.stereo_matches = frame.stereo_matches;
  const Rigid3d T_body_left = rig_.T_body_left;
  const Matrix6d ad_body_left = Adjoint(T_body_left);

  Rigid3d T_key_curr = Rigid3d::Identity();
  Matrix6d covariance_key_curr = Matrix6d::Zero();
  bool new_keyframe = true;
  if (state.keyframe) {
    const Frame& key = *state.keyframe;
    const PinholeCamera left_camera(rig_.left), right_camera(rig_.right);
    // Temporal matching keyframe -> current in one camera, inside a window around the position
    // predicted with the motion prior; only stereo-matched keypoints on both sides take part.
    auto temporal = [&](bool right_side, const Rigid3d& T_curr_key_predicted, double radius_px,
                        std::int64_t* pairs) {
      const auto& curr_points = right_side ? frame.right_points : frame.left_points;
      const auto& curr_stereo = right_side ? frame.left_of_right : frame.right_of_left;
      const features::KeypointGrid grid(curr_points, {left.cols, left.rows}, kGridCellPx);
      const PinholeCamera& camera = right_side ? right_camera : left_camera;
      const Rigid3d T_cam_left = right_side ? rig_.T_right_left : Rigid3d::Identity();
      const auto& key_stereo = right_side ? key.left_of_right : key.right_of_left;
      features::MatchStats stats;
      auto matches = features::MatchGated(
          right_side ? key.descriptors_right_f : key.descriptors_left_f,
          right_side ? frame.descriptors_right_f : frame.descriptors_left_f,
          [&](int q, std::vector<int>* candidates) {
            if (key_stereo[q] < 0) return;
            const int key_left = right_side ? key_stereo[q] : q;
            const auto predicted = camera.Project(T_cam_left * (T_curr_key_predicted * key.p_left[key_left]));
            if (!predicted) return;
            const auto x = static_cast<float>(predicted->x()), y = static_cast<float>(predicted->y());
            const auto r = static_cast<float>(radius_px);
            grid.QueryBox(x - r, y - r, x + r, y + r, candidates);
            std::erase_if(*candidates, [&](int c) { return curr_stereo[c] < 0; });
          },
          options_.matcher.ratio, &stats);
      *pairs += stats.pairs_compared;
      std::vector<int> map(right_side ? key.right_points.size() : key.left_points.size(), -1);
      for (const auto& m : matches) map[m.query] = m.train;
      return map;
    };
    // The step's predicted left-camera motion: the rover's odometry when given, else constant velocity.
    std::optional<Rigid3d> step_prior = state.velocity;
    if (T_prev_curr_body_prior)
      step_prior = rig_.T_body_left.inverse() * *T_prev_curr_body_prior * rig_.T_body_left;
    const bool have_prior = step_prior.has_value();
    const Rigid3d T_key_curr_predicted = have_prior ? state.T_key_prev * *step_prior : state.T_key_prev;
    MotionEstimate estimate;
    for (int attempt = 0; attempt < 2 && !estimate.valid; ++attempt) {
      const bool wide = attempt == 1 || !have_prior;
      if (attempt == 1 && !have_prior) break;
      const double radius = wide ? options_.temporal_radius_no_prior_px : options_.temporal_radius_px;
      const Rigid3d T_curr_key_predicted = (attempt == 1 ? state.T_key_prev : T_key_curr_predicted).inverse();
      const auto left_map = temporal(false, T_curr_key_predicted, radius, &result.workload.pairs_compared_temporal_left);
      const auto right_map =
          temporal(true, T_curr_key_predicted, radius, &result.workload.pairs_compared_temporal_right);
      // Circular consistency (Figure 2): key left -> curr left -> curr right == key right -> curr right.
      std::vector<MotionCorrespondence> correspondences;
      result.temporal_matches_left = result.temporal_matches_right = 0;
      for (int kl = 0; kl < static_cast<int>(key.left_points.size()); ++kl) {
        const int kr = key.right_of_left[kl];
        if (kr < 0) continue;
        const int cl = left_map[kl], cr = right_map[kr];
        result.temporal_matches_left += cl >= 0;
        result.temporal_matches_right += cr >= 0;
        if (cl < 0 || cr < 0 || frame.right_of_left[cl] != cr) continue;
        correspondences.push_back({key.p_left[kl], frame.p_left[cl], ToEigen(key.left_points[kl]),
                                   ToEigen(key.right_points[kr]), ToEigen(frame.left_points[cl]),
                                   ToEigen(frame.right_points[cr])});
      }
      result.circular_matches = static_cast<int>(correspondences.size());
      estimate = EstimateMotion(rig_, correspondences, options_.motion);
      result.workload.ransac_iterations += estimate.ransac_iterations;
      if (estimate.valid) {
        std::vector<double> flow;
        for (int i : estimate.inliers) flow.push_back((correspondences[i].left_curr_px - correspondences[i].left_prev_px).norm());
        new_keyframe = Median(flow) >= options_.keyframe_min_flow_px;
      }
    }
    result.motion_valid = estimate.valid;
    result.inliers = static_cast<int>(estimate.inliers.size());
    result.rms_reprojection_px = estimate.rms_reprojection_px;
    if (estimate.valid) {
      T_key_curr = estimate.T_prev_curr;
      covariance_key_curr = estimate.covariance;
    } else {
      // Lost: coast on the motion prior with a wide uncertainty and restart from this frame.
      result.message = "tracking lost: " + estimate.message;
      T_key_curr = T_key_curr_predicted;
      covariance_key_curr = Matrix6d::Identity() * 1e-2;
      new_keyframe = true;
    }
  }
  // Compose in the site frame (right perturbations): Sigma_curr = Ad(T^-1) Sigma_key Ad^T + Sigma_rel.
  const Rigid3d T_site_left = state.T_site_left_key * T_key_curr;
  const Matrix6d ad_inverse = Adjoint(T_key_curr.inverse());
  const Matrix6d covariance_site_left =
      ad_inverse * state.covariance_site_left_key * ad_inverse.transpose() + covariance_key_curr;
  result.T_site_body = T_site_left * T_body_left.inverse();
  result.covariance_site_body = ad_body_left * covariance_site_left * ad_body_left.transpose();
  result.T_prev_curr = state.T_site_body_prev.inverse() * result.T_site_body;
  result.covariance_prev_curr = ad_body_left * covariance_key_curr * ad_body_left.transpose();
  result.keyframe_index = state.keyframe ? state.keyframe_index : result.frame_index;
  result.is_keyframe = new_keyframe;

  // Motion prior for the next frame: this step's motion in the left camera.
  const Rigid3d T_prev_curr_left = state.T_key_prev.inverse() * T_key_curr;
  if (result.motion_valid) {
    state.velocity = T_prev_curr_left;
  } else if (state.keyframe) {
    state.velocity.reset();
  }
  result.keypoints_left = frame.left;
  result.keypoints_right = frame.right;
  result.descriptors_left = frame.descriptors_left;
  result.descriptors_right = frame.descriptors_right;
  if (new_keyframe) {
    state.keyframe = std::move(frame);
    state.keyframe_index = result.frame_index;
    state.T_site_left_key = T_site_left;
    state.covariance_site_left_key = covariance_site_left;
    state.T_key_prev = Rigid3d::Identity();
  } else {
    state.T_key_prev = T_key_curr;
  }
  state.T_site_body_prev = result.T_site_body;
  trajectory_.push_back(result.T_site_body);
  return result;
}

}  // namespace rovernav::vo
