// Rover landmarks (002 4.1.3, 4.3): the stereo covariance along and across the viewing ray, and
// the merging of observations into landmarks with the covariance of their mean.
#include "roi/landmarks.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

namespace rovernav::roi {
namespace {

RectifiedStereo Stereo() { return {500, 500, 320, 314, 240, 0.2}; }

TEST(StereoPointCovariance, DisparityNoiseLiesAlongTheViewingRay) {
  const RectifiedStereo stereo = Stereo();
  const Eigen::Vector3d p(1.0, 0.5, 5.0);
  const Eigen::Matrix3d cov = StereoPointCovariance(p, stereo, 0.5, 0.0);  // no pixel noise
  // sigma_Z = Z^2 / (fx B) sigma_d = 25 / 100 * 0.5.
  EXPECT_NEAR(std::sqrt(cov(2, 2)), 0.125, 1e-12);
  // Rank one along the ray (x/Z, y/Z, 1): the cross terms are those of the ray.
  const Eigen::Vector3d ray = p / p.z();
  EXPECT_NEAR((cov - 0.125 * 0.125 * ray * ray.transpose()).norm(), 0, 1e-15);
  EXPECT_NEAR(cov(0, 2), 0.2 * 0.125 * 0.125, 1e-15);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  EXPECT_NEAR(std::abs(eig.eigenvectors().col(2).dot(p.normalized())), 1, 1e-12);
}

TEST(StereoPointCovariance, MatchesTheScatterOfNoisyTriangulations) {
  // Monte Carlo through the triangulation with the principal-point offset: pixel noise 1 px in
  // u and v, disparity noise 0.3 px.
  const RectifiedStereo stereo = Stereo();
  const Eigen::Vector3d p(0.8, -0.3, 4.0);
  const double u = stereo.fx * p.x() / p.z() + stereo.cx_left, v = stereo.fy * p.y() / p.z() + stereo.cy;
  const double d = stereo.DisparityOfDepth(p.z());
  std::mt19937 rng(3);
  std::normal_distribution<double> pixel(0, 1), disparity(0, 0.3);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d q = *stereo.PointOfDisparity(u + pixel(rng), v + pixel(rng), d + disparity(rng));
    scatter += (q - p) * (q - p).transpose();
  }
  scatter /= n;
  const Eigen::Matrix3d cov = StereoPointCovariance(p, stereo, 0.3, 1.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(scatter(i, j), cov(i, j), 0.03 * std::sqrt(cov(i, i) * cov(j, j))) << i << j;
  EXPECT_GT(cov(0, 2), 0) << "x grows with Z on the right of the axis";
  EXPECT_NEAR(scatter(0, 2) / cov(0, 2), 1, 0.1);
}

LandmarkObservation At(double x, double y, std::int64_t frame, double size_m = 0.3, std::size_t roi = 0) {
  LandmarkObservation o;
  o.roi_index = roi;
  o.frame_id = frame;
  o.p_site = Eigen::Vector3d(x, y, 0);
  o.covariance = 0.01 * Eigen::Matrix3d::Identity();
  o.size_m = size_m;
  return o;
}

TEST(MergeObservation, NearestOfTheClassWithinTheGate) {
  std::vector<LandmarkTrack> landmarks;
  EXPECT_EQ(MergeObservation(landmarks, 1, At(0, 0, 1), 0.5), 0);
  EXPECT_EQ(MergeObservation(landmarks, 1, At(0.3, 0, 2), 0.5), 0) << "within 0.5 m";
  EXPECT_EQ(MergeObservation(landmarks, 2, At(0.15, 0, 2), 0.5), 1) << "another class";
  EXPECT_EQ(MergeObservation(landmarks, 1, At(2, 0, 3), 0.5), 2) << "outside the gate";
  // A 3 m rock widens the gate to half its size.
  EXPECT_EQ(MergeObservation(landmarks, 1, At(3.2, 0, 4, 3.0), 0.5), 2);
  ASSERT_EQ(landmarks.size(), 3u);
  EXPECT_EQ(landmarks[0].observations.size(), 2u);
  EXPECT_EQ(landmarks[0].FramesSeen(), 2);
  // Two ROIs of one frame are one sighting.
  MergeObservation(landmarks, 1, At(0.1, 0, 2), 0.5);
  EXPECT_EQ(landmarks[0].FramesSeen(), 2);
}

TEST(EstimateLandmark, CovarianceOfTheMeanWithTheScatter) {
  LandmarkTrack one{1, {At(1, 2, 1)}};
  const LandmarkEstimate e1 = EstimateLandmark(one);
  EXPECT_EQ(e1.mean, Eigen::Vector3d(1, 2, 0));
  EXPECT_NEAR((e1.covariance - 0.01 * Eigen::Matrix3d::Identity()).norm(), 0, 1e-15) << "n = 1: its own";
  LandmarkTrack two{1, {At(0, 0, 1, 0.2), At(0.2, 0, 2, 0.4)}};
  const LandmarkEstimate e2 = EstimateLandmark(two);
  EXPECT_NEAR(e2.mean.x(), 0.1, 1e-15);
  EXPECT_NEAR(e2.size_m, 0.3, 1e-15);
  // 0.02 / 4 from the observations, plus the scatter 2 x 0.1^2 / (2 x 1) in x.
  EXPECT_NEAR(e2.covariance(0, 0), 0.005 + 0.01, 1e-15);
  EXPECT_NEAR(e2.covariance(1, 1), 0.005, 1e-15);
}

}  // namespace
}  // namespace rovernav::roi
