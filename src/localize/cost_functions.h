#pragma once
// Ceres residuals of the localization refinement (issue 9): VO relative-pose factors, stereo
// reprojection of landmark observations, landmark-to-ROI ties (horizontal and DEM elevation).
// Parameter blocks: a keyframe is a rotation q_site_body (Eigen quaternion x y z w, on
// ceres::EigenQuaternionManifold) and a translation t_site_body (3); a landmark is p_site (3);
// the alignment T_map_site is (yaw_rad, tx_m, ty_m, tz_m). Templated for ceres::AutoDiffCostFunction.
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "localize/types.h"

namespace rovernav::localize {

// Whitened error of the measured motion T_m = T_prev_curr against T_i^-1 T_j:
// e = (w, v) with Exp(e) ~ T_m^-1 T_i^-1 T_j (right perturbation, schema 0002's covariance order),
// residual = L^T e where L L^T is the information (inverse covariance).
struct RelativePoseCost {
  RelativePoseCost(const Rigid3d& T_prev_curr, const Matrix6d& sqrt_information)
      : q_m(RotationOf(T_prev_curr)), t_m(T_prev_curr.translation()), sqrt_info(sqrt_information) {}

  template <typename T>
  bool operator()(const T* q_i_ptr, const T* t_i_ptr, const T* q_j_ptr, const T* t_j_ptr, T* residual) const {
    Eigen::Map<const Eigen::Quaternion<T>> q_i(q_i_ptr), q_j(q_j_ptr);
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_i(t_i_ptr), t_j(t_j_ptr);
    const Eigen::Quaternion<T> q_i_inv = q_i.conjugate();
    const Eigen::Quaternion<T> q_ij = q_i_inv * q_j;
    const Eigen::Matrix<T, 3, 1> t_ij = q_i_inv * (t_j - t_i);
    Eigen::Quaternion<T> q_err = q_m.conjugate().cast<T>() * q_ij;
    if (q_err.w() < T(0)) q_err.coeffs() = -q_err.coeffs();
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = T(2) * q_err.vec();
    e.template tail<3>() = q_m.conjugate().cast<T>() * (t_ij - t_m.cast<T>());
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_info.cast<T>() * e;
    return true;
  }

  Eigen::Quaterniond q_m;
  Eigen::Vector3d t_m;
  Matrix6d sqrt_info;  // upper triangular S with S^T S = information
};

// A landmark seen by the left camera of keyframe k at (u, v) with disparity d (rectified stereo):
// residual = (projection - measurement) / sigma_px for the three coordinates.
struct StereoReprojectionCost {
  StereoReprojectionCost(const StereoCamera& camera, const Observation& observation)
      : fx(camera.fx_px), fy(camera.fy_px), cx(camera.cx_px), cy(camera.cy_px), fb(camera.fx_px * camera.baseline_m),
        q_cam_body(RotationOf(camera.T_body_cam).conjugate()), t_body_cam(camera.T_body_cam.translation()),
        u(observation.u_px), v(observation.v_px), d(observation.disparity_px), inv_sigma(1.0 / observation.sigma_px) {}

  template <typename T>
  bool operator()(const T* q_ptr, const T* t_ptr, const T* p_ptr, T* residual) const {
    Eigen::Map<const Eigen::Quaternion<T>> q_site_body(q_ptr);
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_site_body(t_ptr), p_site(p_ptr);
    const Eigen::Matrix<T, 3, 1> p_body = q_site_body.conjugate() * (p_site - t_site_body);
    const Eigen::Matrix<T, 3, 1> p_cam = q_cam_body.cast<T>() * (p_body - t_body_cam.cast<T>());
    if (p_cam.z() < T(1e-3)) return false;  // behind the camera: Ceres rejects the step
    const T inv_z = T(1) / p_cam.z();
    residual[0] = (T(fx) * p_cam.x() * inv_z + T(cx) - T(u)) * T(inv_sigma);
    residual[1] = (T(fy) * p_cam.y() * inv_z + T(cy) - T(v)) * T(inv_sigma);
    residual[2] = (T(fb) * inv_z - T(d)) * T(inv_sigma);
    return true;
  }

  double fx, fy, cx, cy, fb;
  Eigen::Quaterniond q_cam_body;
  Eigen::Vector3d t_body_cam;
  double u, v, d, inv_sigma;
};

// Horizontal tie of a landmark to an orbital ROI centroid: (Rz(yaw) p_site + t)_xy - roi, / sigma.
struct HorizontalTieCost {
  HorizontalTieCost(const Eigen::Vector2d& roi_map, double sigma_m) : roi(roi_map), inv_sigma(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* alignment, const T* p_site, T* residual) const {
    const T c = cos(alignment[0]), s = sin(alignment[0]);
    residual[0] = (c * p_site[0] - s * p_site[1] + alignment[1] - T(roi.x())) * T(inv_sigma);
    residual[1] = (s * p_site[0] + c * p_site[1] + alignment[2] - T(roi.y())) * T(inv_sigma);
    return true;
  }

  Eigen::Vector2d roi;
  double inv_sigma;
};

// Elevation tie: map z of the landmark against the DEM elevation at the ROI, / sigma.
struct ElevationTieCost {
  ElevationTieCost(double elevation_m, double sigma_m) : z(elevation_m), inv_sigma(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* alignment, const T* p_site, T* residual) const {
    residual[0] = (p_site[2] + alignment[3] - T(z)) * T(inv_sigma);
    return true;
  }

  double z, inv_sigma;
};

// Upper-triangular S with S^T S = covariance^-1 (throws nothing: a singular covariance gets a
// 1e-12 diagonal load first).
Matrix6d SqrtInformation(const Matrix6d& covariance);

}  // namespace rovernav::localize
