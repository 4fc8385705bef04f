#include "vo/stereo_odometry.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "vo/synthetic_scene.h"

namespace rovernav::vo {
namespace {

Rigid3d Motion(double yaw_deg, const Eigen::Vector3d& translation_m) {
  Rigid3d T = Rigid3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = translation_m;
  return T;
}

struct Views {
  cv::Mat left, right;
};

Views RenderPair(const testing::SyntheticScene& scene, const StereoRig& rig, const Rigid3d& T_world_left) {
  return {scene.Render(rig.left, T_world_left), scene.Render(rig.right, T_world_left * rig.T_right_left.inverse())};
}

TEST(StereoOdometryTest, RecoversAKnownMotionFromACleanPair) {
  const StereoRig rig = testing::MakeRig();
  const testing::SyntheticScene scene;
  // The left camera turns 2 degrees and moves 0.25 m forward and 3 cm sideways.
  const Rigid3d T_prev_curr = Motion(2.0, {0.03, -0.01, 0.25});
  const Views a = RenderPair(scene, rig, Rigid3d::Identity());
  const Views b = RenderPair(scene, rig, T_prev_curr);
  StereoOdometry odometry(rig, StereoOdometryOptions{});
  const FrameResult first = odometry.ProcessFrame(a.left, a.right, 0.0);
  EXPECT_FALSE(first.motion_valid);
  EXPECT_TRUE(first.is_keyframe);
  EXPECT_GT(first.keypoints_left.size(), 800u);
  EXPECT_LE(first.keypoints_left.size(), 1250u);
  EXPECT_EQ(first.descriptors_left.rows, static_cast<int>(first.keypoints_left.size()));
  EXPECT_GT(first.stereo_matches, 300);
  const FrameResult second = odometry.ProcessFrame(b.left, b.right, 1.0);
  ASSERT_TRUE(second.motion_valid) << second.message;
  const double rotation_error_deg = RotationAngleDeg(second.T_prev_curr.linear().transpose() * T_prev_curr.linear());
  const double translation_error_m = (second.T_prev_curr.translation() - T_prev_curr.translation()).norm();
  std::printf("synthetic pair: %d stereo, %d circular, %d inliers, rms %.3f px, error %.4f deg %.2f mm\n",
              second.stereo_matches, second.circular_matches, second.inliers, second.rms_reprojection_px,
              rotation_error_deg, 1000 * translation_error_m);
  EXPECT_LT(rotation_error_deg, 0.1);
  EXPECT_LT(translation_error_m, 0.01);
  EXPECT_TRUE(second.is_keyframe);
  // The covariance is symmetric positive definite and its translation sigma is millimetres.
  const Matrix6d& covariance = second.covariance_prev_curr;
  EXPECT_LT((covariance - covariance.transpose()).norm(), 1e-12 + 1e-9 * covariance.norm());
  EXPECT_GT(covariance.ldlt().vectorD().minCoeff(), 0.0);
  EXPECT_LT(std::sqrt(covariance(5, 5)), 0.01);
  // Workload counters of the second frame.
  const Workload& w = second.workload;
  EXPECT_EQ(w.image_width, 512);
  EXPECT_EQ(w.image_height, 384);
  EXPECT_EQ(w.pixels_convolved, 2LL * 5 * 512 * 384);
  EXPECT_GE(w.corners_detected, w.corners_selected);
  EXPECT_EQ(w.descriptors_computed, w.corners_selected);
  EXPECT_GT(w.pairs_compared_stereo, 0);
  EXPECT_GT(w.pairs_compared_temporal_left, 0);
  EXPECT_GT(w.pairs_compared_temporal_right, 0);
  EXPECT_GT(w.ransac_iterations, 0);
  EXPECT_GE(w.triangulated_points, second.stereo_matches);
}

TEST(StereoOdometryTest, StandingStillDoesNotDrift) {
  const StereoRig rig = testing::MakeRig();
  const testing::SyntheticScene scene;
  const Views views = RenderPair(scene, rig, Rigid3d::Identity());
  StereoOdometry odometry(rig, StereoOdometryOptions{});
  cv::RNG rng(5);
  FrameResult last;
  for (int i = 0; i < 12; ++i) {
    // Sensor noise differs between the frames; the scene does not move.
    cv::Mat noise_l(views.left.size(), CV_16S), noise_r(views.left.size(), CV_16S), left, right;
    rng.fill(noise_l, cv::RNG::NORMAL, 0, 1.0);
    rng.fill(noise_r, cv::RNG::NORMAL, 0, 1.0);
    cv::Mat l16, r16;
    views.left.convertTo(l16, CV_16S);
    views.right.convertTo(r16, CV_16S);
    cv::Mat(l16 + noise_l).convertTo(left, CV_8U);
    cv::Mat(r16 + noise_r).convertTo(right, CV_8U);
    last = odometry.ProcessFrame(left, right, i);
    if (i > 0) {
      ASSERT_TRUE(last.motion_valid) << last.message;
      EXPECT_FALSE(last.is_keyframe) << "frame " << i;
      EXPECT_EQ(last.keyframe_index, 0);
    }
  }
  EXPECT_LT(last.T_site_body.translation().norm(), 0.002);
  EXPECT_LT(RotationAngleDeg(last.T_site_body.linear()), 0.02);
}

TEST(StereoOdometryTest, ComposesTheTrajectoryInTheSiteFrame) {
  StereoRig rig = testing::MakeRig();
  // Rover body: x forward, y left, z up; the camera looks forward, 1 m up, 0.5 m ahead.
  Eigen::Matrix3d R_body_left;
  R_body_left << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  rig.T_body_left.linear() = R_body_left;
  rig.T_body_left.translation() = Eigen::Vector3d(0.5, 0, 1.0);
  Rigid3d T_site_body0 = Rigid3d::Identity();
  T_site_body0.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_site_body0.translation() = Eigen::Vector3d(100, -20, 3);
  const testing::SyntheticScene scene;
  StereoOdometry odometry(rig, StereoOdometryOptions{}, T_site_body0);
  Rigid3d T_first_left = Rigid3d::Identity();
  FrameResult result;
  for (int i = 0; i < 4; ++i) {
    const Views views = RenderPair(scene, rig, T_first_left);
    result = odometry.ProcessFrame(views.left, views.right, i);
    if (i == 0) {
      EXPECT_TRUE(result.T_site_body.isApprox(T_site_body0, 1e-12));
    } else {
      ASSERT_TRUE(result.motion_valid) << result.message;
    }
    T_first_left = T_first_left * Motion(1.0, {0.0, 0.0, 0.2});
  }
  const Rigid3d T_first_left_final = T_first_left * Motion(1.0, {0.0, 0.0, 0.2}).inverse();
  const Rigid3d expected = T_site_body0 * rig.T_body_left * T_first_left_final * rig.T_body_left.inverse();
  EXPECT_LT((result.T_site_body.translation() - expected.translation()).norm(), 0.02);
  EXPECT_LT(RotationAngleDeg(result.T_site_body.linear().transpose() * expected.linear()), 0.2);
  ASSERT_EQ(odometry.trajectory().size(), 4u);
  // The body moves forward along its x axis and turns about its z axis (camera yaw about -y).
  EXPECT_GT((T_site_body0.inverse() * result.T_site_body).translation().x(), 0.5);
}

TEST(StereoOdometryTest, RejectsInvalidOptions) {
  StereoOdometryOptions options;
  options.epipolar_band_px = 0;
  EXPECT_THROW(StereoOdometry(testing::MakeRig(), options), InputError);
}

}  // namespace
// Two steps of 0.2 m, then a frame that cannot be matched (a lens cap): without a prior the
// trajectory coasts at constant velocity; with the rover's odometry prior it follows the prior,
// which here says the body pitched 15 degrees and stopped.
TEST(StereoOdometryTest, CoastsOnTheOdometryPriorWhenTrackingIsLost) {
  const StereoRig rig = testing::MakeRig();
  const testing::SyntheticScene scene;
  const Rigid3d step = Motion(0.0, {0.0, 0.0, 0.2});
  Rigid3d pitched = Rigid3d::Identity();
  pitched.linear() = Eigen::AngleAxisd(15 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const cv::Mat cap(384, 512, CV_8UC1, cv::Scalar(40));
  for (const bool with_prior : {false, true}) {
    StereoOdometry odometry(rig, StereoOdometryOptions{});
    Rigid3d T_first_left = Rigid3d::Identity();
    FrameResult result;
    for (int i = 0; i < 3; ++i) {
      const Views views = RenderPair(scene, rig, T_first_left);
      result = odometry.ProcessFrame(views.left, views.right, i, with_prior && i > 0 ? std::optional(step) : std::nullopt);
      if (i > 0) {
        ASSERT_TRUE(result.motion_valid) << result.message;
      }
      T_first_left = T_first_left * step;
    }
    const Rigid3d before = result.T_site_body;
    result = odometry.ProcessFrame(cap, cap, 3, with_prior ? std::optional(pitched) : std::nullopt);
    EXPECT_FALSE(result.motion_valid);
    const Rigid3d expected_step = with_prior ? pitched : step;
    const Rigid3d coasted = before.inverse() * result.T_site_body;
    EXPECT_LT((coasted.translation() - expected_step.translation()).norm(), 0.01) << "with_prior " << with_prior;
    EXPECT_LT(RotationAngleDeg(coasted.linear().transpose() * expected_step.linear()), 0.2) << "with_prior " << with_prior;
  }
}

}  // namespace rovernav::vo
