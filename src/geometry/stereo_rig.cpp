#include "geometry/stereo_rig.h"

#include <cmath>

namespace rovernav {
namespace {

// Empty when the transform is a finite proper rotation plus translation.
std::string CheckRigid(const Rigid3d& transform, const std::string& name) {
  if (!transform.matrix().allFinite()) return name + " contains NaN or infinity";
  const Eigen::Matrix3d R = transform.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    return name + " rotation is not orthonormal with determinant +1";
  }
  if ((transform.matrix().row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() != 0) {
    return name + " is not an affine rigid transform (last row must be 0 0 0 1)";
  }
  return {};
}

}  // namespace

std::string StereoRig::Validate() const {
  if (std::string problem = left.Validate(); !problem.empty()) return "left camera: " + problem;
  if (std::string problem = right.Validate(); !problem.empty()) return "right camera: " + problem;
  if (std::string problem = CheckRigid(T_right_left, "T_right_left"); !problem.empty()) return problem;
  if (std::string problem = CheckRigid(T_body_left, "T_body_left"); !problem.empty()) return problem;
  if (!(BaselineM() > 0)) return "stereo baseline must be positive";
  if (left_model.has_value() != right_model.has_value()) return "only one eye has a CAHV-family model";
  if (left_model) {
    if (std::string problem = left_model->Validate(); !problem.empty()) return "left camera model: " + problem;
    if (std::string problem = right_model->Validate(); !problem.empty()) return "right camera model: " + problem;
  }
  return {};
}

std::optional<TriangulatedPoint> Triangulate(const StereoRig& rig, const Eigen::Vector2d& pixel_left,
                                             const Eigen::Vector2d& pixel_right) {
  const PinholeCamera left(rig.left);
  const PinholeCamera right(rig.right);
  const Eigen::Matrix3d R_right_left = rig.T_right_left.linear();
  const Eigen::Vector3d t_right_left = rig.T_right_left.translation();

  // Both rays in the left camera frame: left from the origin, right from the right camera's centre.
  const Eigen::Vector3d ray_left = left.Unproject(pixel_left);
  const Eigen::Vector3d ray_right = R_right_left.transpose() * right.Unproject(pixel_right);
  const Eigen::Vector3d centre_right = -R_right_left.transpose() * t_right_left;

  // Closest points s*ray_left and centre_right + u*ray_right (both rays have unit length).
  const double b = ray_left.dot(ray_right);
  const double denominator = 1 - b * b;  // sin^2 of the angle between the rays
  constexpr double kMinSin2 = 1e-14;     // rays closer than ~1e-7 rad are treated as parallel
  if (!(denominator > kMinSin2)) return std::nullopt;
  const Eigen::Vector3d w0 = -centre_right;
  const double d = ray_left.dot(w0);
  const double e = ray_right.dot(w0);
  const double s = (b * e - d) / denominator;
  const double u = (e - b * d) / denominator;
  if (!(s > 0) || !(u > 0)) return std::nullopt;  // behind one of the cameras

  TriangulatedPoint result;
  result.p_left = 0.5 * (s * ray_left + centre_right + u * ray_right);
  const auto projected_left = left.Project(result.p_left);
  const auto projected_right = right.Project(rig.T_right_left * result.p_left);
  if (!projected_left || !projected_right) return std::nullopt;
  result.reprojection_error_px =
      0.5 * ((*projected_left - pixel_left).norm() + (*projected_right - pixel_right).norm());
  return result;
}

}  // namespace rovernav
