#include "geometry/icp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rovernav {
namespace {

// A rover-like scene: a gently undulating ground 1-8 m ahead with a few rocks (the rocks and the
// undulation pin down the motion along the ground plane).
std::vector<Eigen::Vector3d> Scene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i) {
    const double x = 1 + 7 * u(rng), y = -4 + 8 * u(rng);
    points.emplace_back(x, y, 0.05 * std::sin(1.3 * x) * std::cos(0.9 * y));
  }
  const Eigen::Vector3d rocks[] = {{3, -1, 0}, {5, 1.5, 0}, {6.5, -2, 0}, {2.5, 2, 0}};
  for (const Eigen::Vector3d& c : rocks)
    for (int i = 0; i < 300; ++i) {
      const double a = 2 * M_PI * u(rng), b = 0.5 * M_PI * u(rng);
      points.push_back(c + 0.25 * Eigen::Vector3d(std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b)));
    }
  return points;
}

Rigid3d Motion(double x_m, double yaw_deg) {
  Rigid3d T = Rigid3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x_m, 0.02, 0.01);
  return T;
}

TEST(Icp, RecoversTheMotionFromAPerturbedStartPointToPlaneAndPointToPoint) {
  const std::vector<Eigen::Vector3d> target = Scene(1);
  const Rigid3d T_target_source = Motion(0.3, 2.0);
  std::vector<Eigen::Vector3d> source;
  for (const Eigen::Vector3d& p : target) source.push_back(T_target_source.inverse() * p);
  // The prior (VO) is off by 5 cm and 1 degree.
  const Rigid3d prior = Motion(0.35, 3.0);
  for (const bool point_to_plane : {true, false}) {
    SCOPED_TRACE(point_to_plane ? "point to plane" : "point to point");
    IcpOptions o;
    o.point_to_plane = point_to_plane;
    ASSERT_EQ(o.Validate(), "");
    const std::optional<IcpResult> r = Icp(source, target, prior, o);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->converged);
    EXPECT_LT((r->T_target_source.translation() - T_target_source.translation()).norm(), 0.005);
    EXPECT_LT(Eigen::AngleAxisd(r->T_target_source.linear() * T_target_source.linear().transpose()).angle(), 1e-3);
    EXPECT_LT(r->rms_m, 0.01);
    EXPECT_GT(r->correspondences, 3000);
  }
}

// A flat plane leaves x, y and yaw free: point-to-plane keeps the prior's values there (and fixes
// the height, roll and pitch), where point-to-point on clouds sampled alike would slide.
TEST(Icp, PointToPlaneKeepsThePriorWhereAPlaneLeavesTheMotionFree) {
  std::vector<Eigen::Vector3d> target, source;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) target.emplace_back(1 + 0.1 * i, -2 + 0.1 * j, 0.0);
  const Rigid3d T_target_source = Motion(0.3, 0.0);  // includes 1 cm of height
  for (const Eigen::Vector3d& p : target) source.push_back(T_target_source.inverse() * p);
  Rigid3d prior = Motion(0.32, 0.5);
  prior.translation().z() = 0.05;  // 4 cm wrong in height
  const std::optional<IcpResult> r = Icp(source, target, prior, IcpOptions{});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->T_target_source.translation().z(), 0.01, 1e-3);
  // x stays at the prior's 0.32 (the truth is 0.30), the yaw at its 0.5 degrees.
  EXPECT_NEAR(r->T_target_source.translation().x(), 0.32, 0.003);
  EXPECT_NEAR(Eigen::AngleAxisd(r->T_target_source.linear()).angle(), 0.5 * M_PI / 180, 1e-3);
  // A prior far tighter than the plane noise keeps the initial motion, height included.
  IcpOptions stiff;
  stiff.prior_sigma_m = 1e-6;
  stiff.prior_sigma_rad = 1e-8;
  const std::optional<IcpResult> held = Icp(source, target, prior, stiff);
  ASSERT_TRUE(held);
  EXPECT_NEAR(held->T_target_source.translation().z(), 0.05, 1e-3);
}

TEST(Icp, NoResultWhenTheCloudsDoNotOverlap) {
  const std::vector<Eigen::Vector3d> target = Scene(2);
  std::vector<Eigen::Vector3d> source;
  for (const Eigen::Vector3d& p : target) source.push_back(p + Eigen::Vector3d(0, 0, 5));  // 5 m above
  EXPECT_FALSE(Icp(source, target, Rigid3d::Identity(), IcpOptions{}));
  EXPECT_FALSE(Icp({}, target, Rigid3d::Identity(), IcpOptions{}));
  IcpOptions bad;
  bad.max_correspondence_m = 0;
  EXPECT_NE(bad.Validate(), "");
}

}  // namespace
}  // namespace rovernav
