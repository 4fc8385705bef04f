#include "geometry/cahv_rectify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace rovernav {

std::string CahvLinearizationOptions::Validate() const {
  if (width < 0 || height < 0) return "rectified image size must not be negative";
  if (!(scale_px >= 0) || !std::isfinite(scale_px)) return "scale_px must be finite and >= 0";
  if (!(range_m > 0) || !std::isfinite(range_m)) return "range_m must be finite and positive";
  if (!(keep_fraction >= 0 && keep_fraction <= 1)) return "keep_fraction must be in [0, 1]";
  return {};
}

namespace {

// The largest focal length at which the rectified image (axes a, h', v', centre (hc, vc)) still
// holds every ray of the border of the central `fraction` of the original image.
double ScaleKeeping(const CahvModel& original, double fraction, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& h_prime, const Eigen::Vector3d& v_prime, double hc, double vc) {
  const CahvCamera camera(original);
  constexpr int kSamplesPerSide = 64;
  const double x0 = (original.width - 1) * (1 - fraction) / 2, x1 = (original.width - 1) - x0;
  const double y0 = (original.height - 1) * (1 - fraction) / 2, y1 = (original.height - 1) - y0;
  double scale_px = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kSamplesPerSide; ++k) {
    const double t = double(k) / kSamplesPerSide;
    for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(x0 + t * (x1 - x0), y0), Eigen::Vector2d(x0 + t * (x1 - x0), y1),
                                         Eigen::Vector2d(x0, y0 + t * (y1 - y0)), Eigen::Vector2d(x1, y0 + t * (y1 - y0))}) {
      const Eigen::Vector3d ray = camera.Unproject(pixel);
      const double depth = ray.dot(a);
      if (!(depth > 1e-6)) {
        throw InputError("linearization: the central " + std::to_string(fraction) +
                         " of the image sees 90 degrees or more off the rectified axis; use a smaller keep_fraction");
      }
      const double x = std::abs(ray.dot(h_prime) / depth), y = std::abs(ray.dot(v_prime) / depth);
      if (x > 0) scale_px = std::min(scale_px, hc / x);  // hc, vc: the rectified centre, half the size
      if (y > 0) scale_px = std::min(scale_px, vc / y);
    }
  }
  return scale_px;
}

}  // namespace

RectifiedCahvPair LinearizeStereoPair(const CahvModel& left, const CahvModel& right,
                                      const CahvLinearizationOptions& options) {
  if (std::string problem = left.Validate(); !problem.empty()) throw InputError("left camera model: " + problem);
  if (std::string problem = right.Validate(); !problem.empty()) throw InputError("right camera model: " + problem);
  if (std::string problem = options.Validate(); !problem.empty()) throw InputError("linearization: " + problem);
  const CahvInternals in_left = InternalsOf(left), in_right = InternalsOf(right);

  // H' along the baseline, A the inputs' mean axis made perpendicular to it, V' = A x H' (the JPL
  // warp's choice): every plane of constant row, (V - yA).(p - C) = 0, then holds both centres.
  const Eigen::Vector3d baseline = right.C - left.C;
  if (!(baseline.norm() > 0)) throw InputError("linearization: the two cameras share one centre C");
  const Eigen::Vector3d h_prime = baseline.normalized();
  if (!(h_prime.dot(in_left.H_prime) > 0)) {
    throw InputError("linearization: the right camera's C is not to the right of the left camera's (along H')");
  }
  const Eigen::Vector3d mean_axis = left.A.normalized() + right.A.normalized();
  const Eigen::Vector3d a = (mean_axis - mean_axis.dot(h_prime) * h_prime).normalized();
  if (!a.allFinite()) throw InputError("linearization: the cameras look along the baseline");
  const Eigen::Vector3d v_prime = a.cross(h_prime);

  const int width = options.width > 0 ? options.width : left.width;
  const int height = options.height > 0 ? options.height : left.height;
  // The mean axis images at the centre of the rectified image.
  const double hc = (width - 1) / 2.0, vc = (height - 1) / 2.0;
  double scale_px = options.scale_px > 0 ? options.scale_px : (in_left.hs + in_left.vs + in_right.hs + in_right.vs) / 4;
  if (options.keep_fraction > 0) {
    scale_px = std::min(ScaleKeeping(left, options.keep_fraction, a, h_prime, v_prime, hc, vc),
                        ScaleKeeping(right, options.keep_fraction, a, h_prime, v_prime, hc, vc));
  }

  RectifiedCahvPair pair;
  pair.range_m = options.range_m;
  CahvModel rectified;
  rectified.type = CahvModelType::kCahv;
  rectified.width = width;
  rectified.height = height;
  rectified.A = a;
  rectified.O = a;
  rectified.H = scale_px * h_prime + hc * a;
  rectified.V = scale_px * v_prime + vc * a;
  pair.left = rectified;
  pair.left.C = left.C;
  pair.right = rectified;
  pair.right.C = right.C;
  return pair;
}

std::optional<Eigen::Vector2d> OriginalPixelOf(const CahvCamera& original, const CahvModel& rectified,
                                               const Eigen::Vector2d& rectified_pixel, double range_m) {
  // The rectified model is CAHV: its ray is the plane intersection, from C.
  const Eigen::Vector3d f = rectified.V - rectified_pixel.y() * rectified.A;
  const Eigen::Vector3d g = rectified.H - rectified_pixel.x() * rectified.A;
  Eigen::Vector3d direction = f.cross(g).normalized();
  if (direction.dot(rectified.A) < 0) direction = -direction;
  return original.Project(rectified.C + range_m * direction);
}

RemapMaps BuildRemapMaps(const CahvModel& original, const CahvModel& rectified, double range_m) {
  const CahvCamera camera(original);
  RemapMaps maps{cv::Mat(rectified.height, rectified.width, CV_32FC1),
                 cv::Mat(rectified.height, rectified.width, CV_32FC1)};
  for (int y = 0; y < rectified.height; ++y) {
    float* row_x = maps.map_x.ptr<float>(y);
    float* row_y = maps.map_y.ptr<float>(y);
    for (int x = 0; x < rectified.width; ++x) {
      const auto pixel = OriginalPixelOf(camera, rectified, Eigen::Vector2d(x, y), range_m);
      const bool inside = pixel && pixel->x() > -0.5 && pixel->y() > -0.5 && pixel->x() < original.width - 0.5 &&
                          pixel->y() < original.height - 0.5;
      row_x[x] = inside ? static_cast<float>(pixel->x()) : -1.0f;
      row_y[x] = inside ? static_cast<float>(pixel->y()) : -1.0f;
    }
  }
  return maps;
}

StereoRig ToPinholeStereoRig(const RectifiedCahvPair& pair, const std::string& name,
                             const Rigid3d& T_body_reference) {
  const CahvInternals in = InternalsOf(pair.left);
  PinholeIntrinsics intrinsics;
  intrinsics.width = pair.left.width;
  intrinsics.height = pair.left.height;
  intrinsics.fx = in.hs;
  intrinsics.fy = in.vs;
  intrinsics.cx = in.hc;
  intrinsics.cy = in.vc;
  StereoRig rig;
  rig.name = name;
  rig.left = intrinsics;
  rig.right = intrinsics;
  rig.T_right_left = Rigid3d::Identity();
  rig.T_right_left.translation() = Eigen::Vector3d(-(pair.right.C - pair.left.C).norm(), 0, 0);
  rig.T_body_left = T_body_reference * CameraFrameOf(pair.left);
  return rig;
}

StereoRig CahvStereoRig(const std::string& name, const CahvModel& left_body, const CahvModel& right_body) {
  if (left_body.width != right_body.width || left_body.height != right_body.height) {
    throw InputError("the left and right camera models are of different image sizes");
  }
  StereoRig rig = ToPinholeStereoRig(LinearizeStereoPair(left_body, right_body), name, Rigid3d::Identity());
  rig.left_model = left_body;
  rig.right_model = right_body;
  return rig;
}

StereoRectifier::StereoRectifier(const StereoRig& rig) {
  if (!rig.left_model || !rig.right_model) return;
  const RectifiedCahvPair pair = LinearizeStereoPair(*rig.left_model, *rig.right_model);
  left_ = BuildRemapMaps(*rig.left_model, pair.left, pair.range_m);
  right_ = BuildRemapMaps(*rig.right_model, pair.right, pair.range_m);
}

cv::Mat StereoRectifier::Warp(const cv::Mat& image, const RemapMaps& maps) {
  if (maps.map_x.empty()) return image;
  cv::Mat warped;
  cv::remap(image, warped, maps.map_x, maps.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return warped;
}

}  // namespace rovernav
