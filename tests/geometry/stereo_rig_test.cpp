#include "geometry/stereo_rig.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "geometry/rectified_stereo.h"
#include "test_util.h"

namespace rovernav {
namespace {

StereoRig TestRig() {
  StereoRig rig;
  rig.name = "navcam";
  rig.left.width = rig.right.width = 1024;
  rig.left.height = rig.right.height = 768;
  rig.left.fx = rig.left.fy = 700;
  rig.left.cx = 510;
  rig.left.cy = 380;
  rig.left.distortion = {-0.2, 0.05, 0.0005, -0.0003, 0.0};
  rig.right = rig.left;
  rig.right.fx = 702;
  rig.right.cx = 515;
  rig.right.distortion = {-0.19, 0.04, -0.0002, 0.0004, 0.001};
  // Right camera 12 cm to the right of the left one, slightly toed in.
  rig.T_right_left =
      MakeRigid(Eigen::Vector3d(-0.12, 0.001, -0.002),
                Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.1, 1, 0.05).normalized())));
  return rig;
}

// A rectified pair whose principal points differ by 6 px (as cv::stereoRectify without
// CALIB_ZERO_DISPARITY leaves them).
StereoRig RectifiedTestRig() {
  StereoRig rig;
  rig.left.width = rig.right.width = 640;
  rig.left.height = rig.right.height = 480;
  rig.left.fx = rig.left.fy = 500;
  rig.left.cx = 320;
  rig.left.cy = 240;
  rig.right = rig.left;
  rig.right.cx = 314;
  rig.T_right_left = MakeRigid(Eigen::Vector3d(-0.2, 0, 0), Eigen::Quaterniond::Identity());
  return rig;
}

TEST(RectifiedStereo, IsRectifiedOnlyWhenRowAligned) {
  StereoRig rig = RectifiedTestRig();
  EXPECT_TRUE(IsRectified(rig)) << "principal points may differ in x";
  EXPECT_FALSE(IsRectified(TestRig()));
  rig.right.cy += 1;
  EXPECT_FALSE(IsRectified(rig)) << "rows not aligned";
  rig = RectifiedTestRig();
  rig.left.distortion[0] = 0.01;
  EXPECT_FALSE(IsRectified(rig)) << "distorted";
  rig = RectifiedTestRig();
  rig.T_right_left = MakeRigid(Eigen::Vector3d(0.2, 0, 0), Eigen::Quaterniond::Identity());
  EXPECT_FALSE(IsRectified(rig)) << "right camera on the left";
  rig.T_right_left = MakeRigid(Eigen::Vector3d(-0.2, 0.001, 0), Eigen::Quaterniond::Identity());
  EXPECT_FALSE(IsRectified(rig)) << "vertical offset";
}

TEST(RectifiedStereo, PointOfDisparityTakesThePrincipalPointOffset) {
  const StereoRig rig = RectifiedTestRig();
  const RectifiedStereo stereo = RectifiedStereo::Of(rig);
  const Eigen::Vector3d p(0.3, -0.1, 4.0);  // left camera frame
  const PinholeCamera left(rig.left), right(rig.right);
  const Eigen::Vector2d ul = *left.Project(p), ur = *right.Project(rig.T_right_left * p);
  const double disparity = ul.x() - ur.x();
  EXPECT_NEAR(disparity, stereo.DisparityOfDepth(4.0), 1e-9);
  const std::optional<Eigen::Vector3d> back = stereo.PointOfDisparity(ul.x(), ul.y(), disparity);
  ASSERT_TRUE(back);
  EXPECT_NEAR((*back - p).norm(), 0, 1e-9);
  // Ignoring the 6 px offset (Z = fx B / d, d = 31 px) would put the point at 3.23 m, not 4 m.
  EXPECT_GT(std::abs(rig.left.fx * 0.2 / disparity - 4.0), 0.5);
  EXPECT_FALSE(stereo.PointOfDisparity(ul.x(), ul.y(), 6.0)) << "at the offset: infinitely far";
  EXPECT_FALSE(stereo.PointOfDisparity(ul.x(), ul.y(), 2.0));
}

TEST(StereoRig, ValidateCatchesBadRigs) {
  EXPECT_EQ(TestRig().Validate(), "");
  EXPECT_NEAR(TestRig().BaselineM(), std::sqrt(0.12 * 0.12 + 0.001 * 0.001 + 0.002 * 0.002), 1e-15);
  StereoRig rig = TestRig();
  rig.T_right_left.translation().setZero();
  EXPECT_NE(rig.Validate(), "");
  rig = TestRig();
  rig.T_right_left.linear() *= 1.1;  // scaled, not a rotation
  EXPECT_NE(rig.Validate(), "");
  rig = TestRig();
  rig.T_body_left.linear() = -Eigen::Matrix3d::Identity();  // a reflection
  EXPECT_NE(rig.Validate(), "");
  rig = TestRig();
  rig.right.fy = 0;
  EXPECT_NE(rig.Validate().find("right camera"), std::string::npos);
  rig = TestRig();
  rig.left.width = 0;
  EXPECT_NE(rig.Validate().find("left camera"), std::string::npos);
  rig = TestRig();
  rig.T_right_left.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(rig.Validate(), "");
}

TEST(StereoRig, TriangulatesRandomPointsExactlyWithoutNoise) {
  const StereoRig rig = TestRig();
  const PinholeCamera left(rig.left), right(rig.right);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> lateral(-0.5, 0.5), depth(0.5, 40);
  int triangulated = 0;
  double worst_relative = 0;
  for (int i = 0; i < 5000; ++i) {
    const double z = depth(rng);
    const Eigen::Vector3d p_left(lateral(rng) * z, lateral(rng) * z, z);
    const auto pixel_left = left.Project(p_left);
    const auto pixel_right = right.Project(rig.T_right_left * p_left);
    ASSERT_TRUE(pixel_left && pixel_right);
    const auto point = Triangulate(rig, *pixel_left, *pixel_right);
    ASSERT_TRUE(point.has_value()) << p_left.transpose();
    // Depth error grows as z^2 / baseline times the (1e-14) ray error.
    EXPECT_LT((point->p_left - p_left).norm(), 1e-8 * z * z) << p_left.transpose();
    worst_relative = std::max(worst_relative, (point->p_left - p_left).norm() / z);
    EXPECT_LT(point->reprojection_error_px, 1e-6);
    ++triangulated;
  }
  EXPECT_EQ(triangulated, 5000);
  RecordProperty("worst_relative_error", test::Sci(worst_relative));
}

TEST(StereoRig, ReprojectionErrorReflectsPixelNoise) {
  const StereoRig rig = TestRig();
  const PinholeCamera left(rig.left), right(rig.right);
  const Eigen::Vector3d p_left(0.3, -0.2, 5);
  const Eigen::Vector2d pixel_left = *left.Project(p_left);
  const Eigen::Vector2d pixel_right = *right.Project(rig.T_right_left * p_left);
  // A vertical (epipolar) offset cannot be explained by any point: the error must show it.
  const auto point = Triangulate(rig, pixel_left, pixel_right + Eigen::Vector2d(0, 2.0));
  ASSERT_TRUE(point.has_value());
  EXPECT_GT(point->reprojection_error_px, 0.3);
  EXPECT_LT(point->reprojection_error_px, 2.0);
}

TEST(StereoRig, RejectsParallelRaysAndPointsBehind) {
  StereoRig rig = TestRig();
  rig.left.distortion = rig.right.distortion = {};
  rig.right = rig.left;
  rig.T_right_left = MakeRigid(Eigen::Vector3d(-0.12, 0, 0), Eigen::Quaterniond::Identity());
  // The same pixel in both rectified views: parallel rays (a point at infinity).
  EXPECT_FALSE(Triangulate(rig, {600, 400}, {600, 400}).has_value());
  // Negative disparity: the rays meet behind the cameras.
  EXPECT_FALSE(Triangulate(rig, {600, 400}, {620, 400}).has_value());
  // Positive disparity d: depth f * b / d.
  const auto point = Triangulate(rig, {600, 400}, {580, 400});
  ASSERT_TRUE(point.has_value());
  EXPECT_NEAR(point->p_left.z(), 700 * 0.12 / 20, 1e-9);
  EXPECT_NEAR(point->reprojection_error_px, 0, 1e-9);
}

TEST(StereoRig, TriangulateWithInvalidIntrinsicsThrows) {
  StereoRig rig = TestRig();
  rig.left.fx = 0;
  EXPECT_THROW(Triangulate(rig, {1, 1}, {1, 1}), InputError);
}

}  // namespace
}  // namespace rovernav
