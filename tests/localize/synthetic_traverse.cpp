#include "localize/synthetic_traverse.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace rovernav::localize::testing {
namespace {

constexpr double kDeg = M_PI / 180.0;

double TerrainZ(double x, double y) { return 1.5 * std::sin(x / 45.0) * std::cos(y / 60.0) + 0.5 * std::sin(0.13 * x + 0.07 * y); }

Eigen::Matrix3d ExpSo3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Rigid3d Pose(const Eigen::Vector3d& p, double yaw) {
  Rigid3d T = Rigid3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

struct Rock {
  Eigen::Vector3d p;
  double size_m;
  LandmarkClass cls;
};

std::vector<Rock> RockField(const Eigen::Vector4d& bounds, const SyntheticOptions& o, std::mt19937_64& rng) {
  const double area = (bounds[2] - bounds[0]) * (bounds[3] - bounds[1]);
  std::poisson_distribution<int> count(o.rock_density_per_m2 * area);
  std::uniform_real_distribution<double> ux(bounds[0], bounds[2]), uy(bounds[1], bounds[3]), u01(0, 1);
  std::exponential_distribution<double> extra(1.0 / o.mean_extra_size_m);
  std::vector<Rock> rocks(static_cast<std::size_t>(count(rng)));
  for (Rock& r : rocks) {
    const double x = ux(rng), y = uy(rng);
    r.size_m = std::min(3.0, o.min_rock_size_m + extra(rng));
    r.p = {x, y, TerrainZ(x, y) + 0.3 * r.size_m};
    r.cls = u01(rng) < o.outcrop_fraction ? LandmarkClass::kOutcrop : LandmarkClass::kRock;
  }
  return rocks;
}

}  // namespace

SyntheticTraverse MakeSyntheticTraverse(const SyntheticOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> u01(0, 1);
  const double noise = o.noise_free ? 0.0 : 1.0;
  SyntheticTraverse s;
  LocalizationInput& in = s.input;
  in.pixel_scale_m = o.pixel_scale_m;
  StereoCamera& cam = in.camera;
  cam = StereoCamera{500, 500, 320, 240, 0.3, Rigid3d::Identity()};
  Eigen::Matrix3d R0;
  R0.col(0) = Eigen::Vector3d(0, -1, 0);  // camera x: body right
  R0.col(1) = Eigen::Vector3d(0, 0, -1);  // camera y: down
  R0.col(2) = Eigen::Vector3d(1, 0, 0);   // camera z: forward
  cam.T_body_cam.linear() = R0 * Eigen::AngleAxisd(-20 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cam.T_body_cam.translation() = Eigen::Vector3d(0.5, 0, 1.5);

  // True path: heading with a smoothly varying curvature.
  const int n = static_cast<int>(o.path_length_m / o.keyframe_spacing_m) + 1;
  double heading = u01(rng) * 2 * M_PI, curvature = 0;
  Eigen::Vector2d xy(0, 0);
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      curvature = 0.98 * curvature + 0.002 * normal(rng);
      curvature = std::clamp(curvature, -0.03, 0.03);
      heading += curvature * o.keyframe_spacing_m;
      xy += o.keyframe_spacing_m * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    }
    s.truth_T_map_body.push_back(Pose({xy.x(), xy.y(), TerrainZ(xy.x(), xy.y())}, heading));
  }
  Eigen::Vector4d bounds(INFINITY, INFINITY, -INFINITY, -INFINITY);
  for (const Rigid3d& T : s.truth_T_map_body) {
    bounds[0] = std::min(bounds[0], T.translation().x());
    bounds[1] = std::min(bounds[1], T.translation().y());
    bounds[2] = std::max(bounds[2], T.translation().x());
    bounds[3] = std::max(bounds[3], T.translation().y());
  }
  bounds += Eigen::Vector4d(-o.margin_m, -o.margin_m, o.margin_m, o.margin_m);
  in.tile_bounds_m = bounds;

  // VO: starts at the prior (truth moved and turned), integrates noisy relative motions.
  const double offset_dir = u01(rng) * 2 * M_PI;
  const Rigid3d& G0 = s.truth_T_map_body.front();
  Rigid3d P0 = G0;
  P0.linear() = Eigen::AngleAxisd(o.prior_yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix() * G0.linear();
  P0.translation() += o.prior_offset_m * Eigen::Vector3d(std::cos(offset_dir), std::sin(offset_dir), 0);
  const Rigid3d T_map_site = G0 * P0.inverse();
  s.truth_yaw_rad = std::atan2(T_map_site.linear()(1, 0), T_map_site.linear()(0, 0));
  s.truth_translation_m = T_map_site.translation();
  Matrix6d covariance = Matrix6d::Zero();
  const double tilt = o.vo_tilt_sigma_deg * kDeg, yaw = o.vo_yaw_sigma_deg * kDeg;
  const double trans = o.vo_translation_sigma_fraction * o.keyframe_spacing_m;
  covariance.diagonal() << tilt * tilt, tilt * tilt, yaw * yaw, trans * trans, trans * trans, trans * trans;
  for (int k = 0; k < n; ++k) {
    Keyframe kf;
    kf.frame_id = 1000 + k;
    if (k == 0) {
      kf.T_site_body = P0;
    } else {
      const Rigid3d rel = s.truth_T_map_body[k - 1].inverse() * s.truth_T_map_body[k];
      Eigen::Matrix<double, 6, 1> e;
      for (int i = 0; i < 6; ++i) e[i] = noise * std::sqrt(covariance(i, i)) * normal(rng);
      Rigid3d perturbation = Rigid3d::Identity();
      perturbation.linear() = ExpSo3(e.head<3>());
      perturbation.translation() = e.tail<3>();
      kf.T_prev_curr = rel * perturbation;
      kf.covariance_prev_curr = covariance;
      kf.T_site_body = in.keyframes.back().T_site_body * kf.T_prev_curr;
    }
    in.keyframes.push_back(kf);
  }

  // Rocks, rover landmarks from those seen in stereo.
  std::vector<Rock> rocks = RockField(bounds, o, rng);
  const double ps = noise * o.pixel_sigma;
  std::vector<int> rock_of_landmark;
  auto observe = [&](const Rock& rock, std::int64_t id) {
    RoverLandmark lm;
    lm.landmark_id = id;
    lm.cls = rock.cls;
    for (int k = 0; k < n && static_cast<int>(lm.observations.size()) < o.max_observations; ++k) {
      const Eigen::Vector3d p_cam = (s.truth_T_map_body[k] * cam.T_body_cam).inverse() * rock.p;
      if (p_cam.z() < o.min_range_m || p_cam.norm() > o.max_range_m) continue;
      const double u = cam.fx_px * p_cam.x() / p_cam.z() + cam.cx_px, v = cam.fy_px * p_cam.y() / p_cam.z() + cam.cy_px;
      if (u < 0 || u > 640 || v < 0 || v > 480) continue;
      Observation obs;
      obs.keyframe = k;
      obs.u_px = u + ps * normal(rng);
      obs.v_px = v + ps * normal(rng);
      obs.disparity_px = cam.fx_px * cam.baseline_m / p_cam.z() + ps * normal(rng);
      obs.sigma_px = o.pixel_sigma;
      lm.observations.push_back(obs);
    }
    if (lm.observations.size() < 2) return false;
    const Observation& first = lm.observations.front();
    const double z = cam.fx_px * cam.baseline_m / first.disparity_px;
    const Eigen::Vector3d p_cam((first.u_px - cam.cx_px) * z / cam.fx_px, (first.v_px - cam.cy_px) * z / cam.fy_px, z);
    lm.p_site = in.keyframes[first.keyframe].T_site_body * cam.T_body_cam * p_cam;
    lm.size_m = rock.size_m * std::max(0.2, 1 + noise * o.rover_size_sigma_fraction * normal(rng));
    in.landmarks.push_back(lm);
    s.truth_landmark_map.push_back(rock.p);
    return true;
  };
  // Only rocks near the path can be seen.
  std::vector<int> rock_roi(rocks.size(), -1);
  for (std::size_t r = 0; r < rocks.size(); ++r) {
    bool near = false;
    for (int k = 0; k < n && !near; k += 5) {
      near = (s.truth_T_map_body[k].translation().head<2>() - rocks[r].p.head<2>()).norm() < o.max_range_m + 6;
    }
    if (near && observe(rocks[r], static_cast<std::int64_t>(r))) rock_of_landmark.push_back(static_cast<int>(r));
  }
  // Spurious rover landmarks: seen, but nothing an orbiter would see (no rock in the tile there).
  const int n_spurious_landmarks =
      o.noise_free ? 0 : static_cast<int>(o.spurious_landmark_fraction * static_cast<double>(in.landmarks.size()));
  for (int i = 0, tries = 0; i < n_spurious_landmarks && tries < 100 * (n_spurious_landmarks + 1); ++tries) {
    const int k = std::uniform_int_distribution<int>(0, n - 1)(rng);
    const Eigen::Vector3d ahead = s.truth_T_map_body[k] * Eigen::Vector3d(6 + 4 * u01(rng), 6 * (u01(rng) - 0.5), 0);
    Rock fake{{ahead.x(), ahead.y(), TerrainZ(ahead.x(), ahead.y()) + 0.1}, 0.3 + 0.5 * u01(rng), LandmarkClass::kRock};
    if (observe(fake, 1000000 + i)) {
      rock_of_landmark.push_back(-1);
      ++i;
    }
  }

  // Orbital ROIs: the big rocks of this field (or of another one for a wrong tile), plus spurious ones.
  std::vector<Rock> orbital_rocks = rocks;
  if (o.wrong_tile) {
    std::mt19937_64 other(o.seed * 7919 + 17);
    orbital_rocks = RockField(bounds, o, other);
  }
  const double roi_sigma = noise * o.roi_sigma_px * o.pixel_scale_m;
  for (std::size_t r = 0; r < orbital_rocks.size(); ++r) {
    const Rock& rock = orbital_rocks[r];
    if (rock.size_m < o.min_orbital_size_m || (!o.noise_free && u01(rng) > o.orbital_detection_rate)) continue;
    OrbitalRoi roi;
    roi.roi_id = static_cast<std::int64_t>(in.rois.size()) + 1;
    roi.cls = rock.cls;
    roi.p_map = rock.p.head<2>() + roi_sigma * Eigen::Vector2d(normal(rng), normal(rng));
    roi.size_m = rock.size_m * std::max(0.2, 1 + noise * o.orbital_size_sigma_fraction * normal(rng));
    roi.elevation_m = rock.p.z() + noise * o.dem_sigma_m * normal(rng);
    if (!o.wrong_tile) rock_roi[r] = static_cast<int>(in.rois.size());
    in.rois.push_back(roi);
  }
  const int n_real = static_cast<int>(in.rois.size());
  const int n_spurious = o.noise_free ? 0 : static_cast<int>(o.spurious_roi_fraction / (1 - o.spurious_roi_fraction) * n_real);
  std::uniform_real_distribution<double> ux(bounds[0], bounds[2]), uy(bounds[1], bounds[3]);
  std::exponential_distribution<double> extra(1.0 / o.mean_extra_size_m);
  for (int i = 0; i < n_spurious; ++i) {
    OrbitalRoi roi;
    roi.roi_id = static_cast<std::int64_t>(in.rois.size()) + 1;
    roi.cls = u01(rng) < o.outcrop_fraction ? LandmarkClass::kOutcrop : LandmarkClass::kRock;
    roi.p_map = {ux(rng), uy(rng)};
    roi.size_m = std::min(3.0, o.min_orbital_size_m + extra(rng));
    roi.elevation_m = TerrainZ(roi.p_map.x(), roi.p_map.y()) + noise * o.dem_sigma_m * normal(rng);
    in.rois.push_back(roi);
  }
  for (int r : rock_of_landmark) s.truth_roi.push_back(r >= 0 ? rock_roi[static_cast<std::size_t>(r)] : -1);
  return s;
}

TrajectoryErrors HorizontalErrors(const std::vector<Rigid3d>& estimate, const std::vector<Rigid3d>& truth) {
  TrajectoryErrors e;
  double sum2 = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double d = (estimate[k].translation() - truth[k].translation()).head<2>().norm();
    sum2 += d * d;
    e.max_m = std::max(e.max_m, d);
  }
  e.rms_m = std::sqrt(sum2 / static_cast<double>(truth.size()));
  e.final_m = (estimate.back().translation() - truth.back().translation()).head<2>().norm();
  return e;
}

std::vector<Rigid3d> VoOnlyAnchored(const LocalizationInput& input, const Rigid3d& truth_first) {
  std::vector<Rigid3d> out;
  const Rigid3d anchor = truth_first * input.keyframes.front().T_site_body.inverse();
  for (const Keyframe& kf : input.keyframes) out.push_back(anchor * kf.T_site_body);
  return out;
}

}  // namespace rovernav::localize::testing
