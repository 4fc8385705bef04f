#include "localize/refinement.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "core/stopwatch.h"
#include "localize/cost_functions.h"

namespace rovernav::localize {
namespace {

Eigen::Matrix3d Rz(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// d(Rz(yaw) p + t)/d(yaw, t): 3 x 4.
Eigen::Matrix<double, 3, 4> AlignmentJacobian(double yaw, const Eigen::Vector3d& p_site) {
  Eigen::Matrix<double, 3, 4> J = Eigen::Matrix<double, 3, 4>::Zero();
  const double c = std::cos(yaw), s = std::sin(yaw);
  J(0, 0) = -s * p_site.x() - c * p_site.y();
  J(1, 0) = c * p_site.x() - s * p_site.y();
  J.block<3, 3>(0, 1).setIdentity();
  return J;
}

Eigen::Matrix3d MapCovariance(double yaw, const Eigen::Vector3d& p_site, const Eigen::Matrix4d& aa,
                              const Eigen::Matrix3d& pp, const Eigen::Matrix<double, 4, 3>& ap) {
  const Eigen::Matrix<double, 3, 4> Ja = AlignmentJacobian(yaw, p_site);
  const Eigen::Matrix3d R = Rz(yaw);
  const Eigen::Matrix3d cross = Ja * ap * R.transpose();
  return Ja * aa * Ja.transpose() + R * pp * R.transpose() + cross + cross.transpose();
}

}  // namespace

Matrix6d SqrtInformation(const Matrix6d& covariance) {
  const Matrix6d symmetric = 0.5 * (covariance + covariance.transpose()) + 1e-12 * Matrix6d::Identity();
  const Matrix6d information = symmetric.inverse();
  Eigen::LLT<Matrix6d> llt(0.5 * (information + information.transpose()));
  return llt.matrixU();  // U^T U = information
}

Rigid3d AlignmentTransform(const Eigen::Vector4d& alignment) {
  Rigid3d T = Rigid3d::Identity();
  T.linear() = Rz(alignment[0]);
  T.translation() = alignment.tail<3>();
  return T;
}

// An observation this many Huber widths out is rejected: its Huber weight is a third of an
// inlier's or less, and a landmark with only such observations is held by none of them.
constexpr double kRejectedHuberWidths = 3.0;

RefinementOutput Refine(const LocalizationInput& input, const RefinementState& initial,
                        const std::vector<std::pair<int, int>>& ties, const LocalizeOptions& options,
                        bool compute_covariance) {
  RefinementOutput out;
  const std::size_t n_kf = input.keyframes.size(), n_lm = input.landmarks.size();
  std::vector<Eigen::Quaterniond> q(n_kf);
  std::vector<Eigen::Vector3d> t(n_kf);
  for (std::size_t k = 0; k < n_kf; ++k) {
    q[k] = RotationOf(initial.T_site_body[k]);
    t[k] = initial.T_site_body[k].translation();
  }
  std::vector<Eigen::Vector3d> p = initial.p_site;
  Eigen::Vector4d alignment = initial.alignment;

  // Manifolds outlive the problem, which does not own them.
  ceres::EigenQuaternionManifold quaternion_manifold;
  ceres::SubsetManifold fixed_z(4, {3});
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (std::size_t k = 0; k < n_kf; ++k) {
    problem.AddParameterBlock(q[k].coeffs().data(), 4, &quaternion_manifold);
    problem.AddParameterBlock(t[k].data(), 3);
  }
  problem.AddParameterBlock(alignment.data(), 4);
  for (std::size_t k = 1; k < n_kf; ++k) {
    const Keyframe& kf = input.keyframes[k];
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseCost, 6, 4, 3, 4, 3>(
        new RelativePoseCost(kf.T_prev_curr, SqrtInformation(kf.covariance_prev_curr)));
    problem.AddResidualBlock(cost, nullptr, q[k - 1].coeffs().data(), t[k - 1].data(), q[k].coeffs().data(), t[k].data());
  }
  std::vector<char> in_problem(n_lm, 0);
  for (std::size_t l = 0; l < n_lm; ++l) {
    for (const Observation& o : input.landmarks[l].observations) {
      auto* cost = new ceres::AutoDiffCostFunction<StereoReprojectionCost, 3, 4, 3, 3>(
          new StereoReprojectionCost(input.camera, o));
      const auto k = static_cast<std::size_t>(o.keyframe);
      problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_sigmas), q[k].coeffs().data(), t[k].data(),
                               p[l].data());
      in_problem[l] = 1;
    }
  }
  const double sigma_h = options.tie_sigma_px * input.pixel_scale_m;
  int elevation_ties = 0;
  for (auto [l, r] : ties) {
    if (!in_problem[static_cast<std::size_t>(l)]) continue;  // a landmark needs observations to be tied
    const OrbitalRoi& roi = input.rois[static_cast<std::size_t>(r)];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HorizontalTieCost, 2, 4, 3>(
                                 new HorizontalTieCost(roi.p_map, sigma_h)),
                             new ceres::HuberLoss(options.huber_sigmas), alignment.data(), p[static_cast<std::size_t>(l)].data());
    if (roi.elevation_m) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ElevationTieCost, 1, 4, 3>(
                                   new ElevationTieCost(*roi.elevation_m, options.dem_sigma_m)),
                               new ceres::HuberLoss(options.huber_sigmas), alignment.data(),
                               p[static_cast<std::size_t>(l)].data());
      ++elevation_ties;
    }
  }
  // Gauge: the first keyframe stays where VO put it; without ties, the alignment stays too, and
  // without elevations its z does (a SubsetManifold on the alignment).
  problem.SetParameterBlockConstant(q[0].coeffs().data());
  problem.SetParameterBlockConstant(t[0].data());
  if (ties.empty()) {
    problem.SetParameterBlockConstant(alignment.data());
  } else if (elevation_ties == 0) {
    problem.SetManifold(alignment.data(), &fixed_z);
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 2;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const auto solve_start = std::chrono::steady_clock::now();
  ceres::Solve(solver_options, &problem, &summary);
  out.solve_s = SecondsSince(solve_start);
  out.usable = summary.IsSolutionUsable();
  out.brief_report = summary.BriefReport();
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;

  out.vo_chi2.assign(n_kf, 0.0);
  for (std::size_t k = 1; k < n_kf; ++k) {
    const Keyframe& kf = input.keyframes[k];
    const RelativePoseCost cost(kf.T_prev_curr, SqrtInformation(kf.covariance_prev_curr));
    Eigen::Matrix<double, 6, 1> r;
    cost(q[k - 1].coeffs().data(), t[k - 1].data(), q[k].coeffs().data(), t[k].data(), r.data());
    out.vo_chi2[k] = r.squaredNorm();
  }
  out.state.T_site_body.resize(n_kf);
  for (std::size_t k = 0; k < n_kf; ++k) out.state.T_site_body[k] = MakeRigid(t[k], q[k]);
  out.state.p_site = p;
  out.state.alignment = alignment;
  out.position_covariance.assign(n_kf, Eigen::Matrix3d::Zero());
  out.yaw_sigma_rad.assign(n_kf, 0.0);
  out.landmark_covariance.assign(n_lm, Eigen::Matrix3d::Zero());

  // A landmark whose every observation lies beyond the robust loss at the solution (one that
  // merged two rocks) has lost its pull: the solver leaves it drifting along its rays, towards
  // infinity, where its Jacobian vanishes and the marginal covariance is rank-deficient. It
  // informs no pose, so it leaves the problem before the covariance and gets no position. A tied
  // landmark stays: the tie holds it.
  out.landmark_rejected.assign(n_lm, 0);
  std::vector<char> tied(n_lm, 0);
  for (auto [l, r] : ties) tied[static_cast<std::size_t>(l)] = 1;
  const double reject_sigmas = kRejectedHuberWidths * options.huber_sigmas;
  for (std::size_t l = 0; l < n_lm; ++l) {
    if (!in_problem[l] || tied[l]) continue;
    const auto& observations = input.landmarks[l].observations;
    const bool one_fits = std::any_of(observations.begin(), observations.end(), [&](const Observation& o) {
      const auto k = static_cast<std::size_t>(o.keyframe);
      Eigen::Vector3d r;
      const bool in_front =
          StereoReprojectionCost(input.camera, o)(q[k].coeffs().data(), t[k].data(), p[l].data(), r.data());
      return in_front && r.norm() <= reject_sigmas;
    });
    if (one_fits) continue;
    out.landmark_rejected[l] = 1;
    in_problem[l] = 0;
    if (out.usable) problem.RemoveParameterBlock(p[l].data());
  }
  if (!compute_covariance || !out.usable || ties.empty()) return out;

  const auto covariance_start = std::chrono::steady_clock::now();
  ceres::Covariance::Options covariance_options;
  covariance_options.num_threads = 2;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  const double* a = alignment.data();
  blocks.push_back({a, a});
  for (std::size_t k = 1; k < n_kf; ++k) {
    blocks.push_back({t[k].data(), t[k].data()});
    blocks.push_back({a, t[k].data()});
    blocks.push_back({q[k].coeffs().data(), q[k].coeffs().data()});
    blocks.push_back({a, q[k].coeffs().data()});
  }
  for (std::size_t l = 0; l < n_lm; ++l) {
    if (!in_problem[l]) continue;
    blocks.push_back({p[l].data(), p[l].data()});
    blocks.push_back({a, p[l].data()});
  }
  if (!covariance.Compute(blocks, &problem)) {
    out.covariance_s = SecondsSince(covariance_start);
    return out;
  }
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> aa;
  covariance.GetCovarianceBlock(a, a, aa.data());
  out.alignment_covariance = aa;
  const double yaw = alignment[0];
  for (std::size_t k = 0; k < n_kf; ++k) {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> tt = Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> at = Eigen::Matrix<double, 4, 3>::Zero();
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> qq = Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> aq = Eigen::Matrix<double, 4, 3>::Zero();
    if (k > 0) {
      covariance.GetCovarianceBlock(t[k].data(), t[k].data(), tt.data());
      covariance.GetCovarianceBlock(a, t[k].data(), at.data());
      covariance.GetCovarianceBlockInTangentSpace(q[k].coeffs().data(), q[k].coeffs().data(), qq.data());
      covariance.GetCovarianceBlockInTangentSpace(a, q[k].coeffs().data(), aq.data());
    }
    out.position_covariance[k] = MapCovariance(yaw, t[k], aa, tt, at);
    // EigenQuaternionManifold perturbs on the left (site frame), so its z is the yaw perturbation.
    out.yaw_sigma_rad[k] = std::sqrt(std::max(0.0, aa(0, 0) + qq(2, 2) + 2 * aq(0, 2)));
  }
  for (std::size_t l = 0; l < n_lm; ++l) {
    if (!in_problem[l]) continue;
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> pp;
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> ap;
    covariance.GetCovarianceBlock(p[l].data(), p[l].data(), pp.data());
    covariance.GetCovarianceBlock(a, p[l].data(), ap.data());
    out.landmark_covariance[l] = MapCovariance(yaw, p[l], aa, pp, ap);
  }
  out.covariance_ok = true;
  out.covariance_s = SecondsSince(covariance_start);
  return out;
}

}  // namespace rovernav::localize
