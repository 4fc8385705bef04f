// Ceres cost functions against numeric derivatives (issue 9 tests).
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "localize/cost_functions.h"

namespace rovernav::localize {
namespace {

// Jacobians of the AutoDiff and central NumericDiff versions of the same functor agree.
template <typename Functor, int kResiduals, int... kBlocks>
void ExpectSameJacobians(const Functor& functor, std::vector<std::vector<double>> parameters, double tolerance) {
  ceres::AutoDiffCostFunction<Functor, kResiduals, kBlocks...> autodiff(new Functor(functor));
  ceres::NumericDiffCostFunction<Functor, ceres::CENTRAL, kResiduals, kBlocks...> numeric(new Functor(functor));
  std::vector<const double*> blocks;
  for (auto& p : parameters) blocks.push_back(p.data());
  const std::vector<int> sizes = {kBlocks...};
  std::vector<std::vector<double>> ja(sizes.size()), jn(sizes.size());
  std::vector<double*> pa, pn;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    ja[i].resize(kResiduals * sizes[i]);
    jn[i].resize(kResiduals * sizes[i]);
    pa.push_back(ja[i].data());
    pn.push_back(jn[i].data());
  }
  double ra[kResiduals], rn[kResiduals];
  ASSERT_TRUE(autodiff.Evaluate(blocks.data(), ra, pa.data()));
  ASSERT_TRUE(numeric.Evaluate(blocks.data(), rn, pn.data()));
  for (int i = 0; i < kResiduals; ++i) EXPECT_NEAR(ra[i], rn[i], 1e-12);
  double largest = 0;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    for (std::size_t i = 0; i < ja[b].size(); ++i) {
      EXPECT_NEAR(ja[b][i], jn[b][i], tolerance * (1 + std::abs(ja[b][i]))) << "block " << b << " entry " << i;
      largest = std::max(largest, std::abs(ja[b][i]));
    }
  }
  EXPECT_GT(largest, 1e-3);  // the Jacobian is not trivially zero
}

std::vector<double> Quaternion(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return {q.x(), q.y(), q.z(), q.w()};
}

std::vector<double> Vector(std::mt19937_64& rng, int size, double scale) {
  std::normal_distribution<double> n(0, scale);
  std::vector<double> v(static_cast<std::size_t>(size));
  for (double& x : v) x = n(rng);
  return v;
}

TEST(CostFunctionTest, RelativePoseAutoDiffMatchesNumericDiff) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const auto qm = Quaternion(rng);
    const Rigid3d T_m = MakeRigid({0.5, -0.2, 0.1}, Eigen::Quaterniond(qm[3], qm[0], qm[1], qm[2]));
    Matrix6d covariance = Matrix6d::Identity() * 1e-4;
    covariance(0, 3) = covariance(3, 0) = 2e-5;
    const RelativePoseCost cost(T_m, SqrtInformation(covariance));
    ExpectSameJacobians<RelativePoseCost, 6, 4, 3, 4, 3>(cost, {Quaternion(rng), Vector(rng, 3, 2), Quaternion(rng), Vector(rng, 3, 2)}, 1e-6);
  }
}

TEST(CostFunctionTest, RelativePoseIsZeroAtTheMeasurementAndWhitened) {
  const Rigid3d T_i = MakeRigid({1, 2, 3}, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())));
  const Rigid3d T_m = MakeRigid({0.8, 0.1, 0}, Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ())));
  const Rigid3d T_j = T_i * T_m;
  const Matrix6d covariance = Matrix6d::Identity() * 0.01;  // sigma 0.1
  const RelativePoseCost cost(T_m, SqrtInformation(covariance));
  Eigen::Quaterniond qi = RotationOf(T_i), qj = RotationOf(T_j);
  Eigen::Vector3d ti = T_i.translation(), tj = T_j.translation();
  double r[6];
  cost(qi.coeffs().data(), ti.data(), qj.coeffs().data(), tj.data(), r);
  for (double x : r) EXPECT_NEAR(x, 0, 1e-12);
  tj += T_j.linear() * Eigen::Vector3d(0.1, 0, 0);  // one sigma along the body x of j
  cost(qi.coeffs().data(), ti.data(), qj.coeffs().data(), tj.data(), r);
  EXPECT_NEAR(r[3], 1.0, 1e-9);
}

TEST(CostFunctionTest, StereoReprojectionAutoDiffMatchesNumericDiff) {
  StereoCamera camera;
  camera.T_body_cam.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  camera.T_body_cam.translation() = Eigen::Vector3d(0.5, 0, 1.5);
  Observation o{0, 300, 260, 20, 0.5};
  const StereoReprojectionCost cost(camera, o);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    // A point 4-10 m ahead of a body near the origin with small rotation.
    std::vector<double> q = {0.01 * trial, -0.02, 0.03, 1};
    Eigen::Map<Eigen::Quaterniond>(q.data()).normalize();
    std::vector<double> t = Vector(rng, 3, 0.2);
    std::vector<double> p = {4.0 + 0.3 * trial, 0.5 * std::sin(trial), 0.2};
    ExpectSameJacobians<StereoReprojectionCost, 3, 4, 3, 3>(cost, {q, t, p}, 1e-6);
  }
}

TEST(CostFunctionTest, TiesAutoDiffMatchNumericDiff) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const HorizontalTieCost tie(Eigen::Vector2d(10, -4), 0.25);
    const ElevationTieCost elevation(3.0, 0.5);
    std::vector<double> alignment = Vector(rng, 4, 1), p = Vector(rng, 3, 20);
    ExpectSameJacobians<HorizontalTieCost, 2, 4, 3>(tie, {alignment, p}, 1e-6);
    ExpectSameJacobians<ElevationTieCost, 1, 4, 3>(elevation, {alignment, p}, 1e-6);
  }
}

TEST(CostFunctionTest, StereoReprojectionRejectsPointsBehindTheCamera) {
  StereoCamera camera;  // camera = body: z forward
  const StereoReprojectionCost cost(camera, Observation{0, 320, 240, 15, 0.5});
  const double q[4] = {0, 0, 0, 1}, t[3] = {0, 0, 0}, p[3] = {0, 0, -5};
  double r[3];
  EXPECT_FALSE(cost(q, t, p, r));
  const double ahead[3] = {0, 0, 10};  // 500 * 0.3 / 10 = 15 px disparity, at the principal point
  EXPECT_TRUE(cost(q, t, ahead, r));
  for (double x : r) EXPECT_NEAR(x, 0, 1e-12);
}

}  // namespace
}  // namespace rovernav::localize
