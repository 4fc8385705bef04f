#include "sim/cahv_eye.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/units.h"

namespace rovernav::sim {

namespace {

// Past this field angle a corner's depth along A is meaningless for the truth maps (<= 0 at 90).
constexpr double kMaxCornerFieldDeg = 89.0;
// A face's inverse depth changes by less than this fraction per face pixel on one surface (the
// grazing ground at the far range changes ~10 %); more is an occlusion edge.
constexpr double kSameSurfaceJump = 0.25;

double LinearityOf(const RigOptions& rig) {
  if (rig.camera_model == "cahvor" || rig.cahvore_type == 1) return 1.0;
  if (rig.cahvore_type == 2) return 0.0;
  return rig.cahvore_linearity;
}

// Gennery 2006's chi(theta) for a linearity P in [0, 1]: tan(P theta) / P, theta at P = 0.
double ChiOfFieldAngle(double linearity, double theta_rad) {
  return linearity > 1e-12 ? std::tan(linearity * theta_rad) / linearity : theta_rad;
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The cube faces around the optical axis (z): front, right (+x), left (-x), down (+y), up (-y),
// as R_camera_face (columns: the face's x, y, z in the eye's frame). No back face: the eye sees
// less than 90 degrees off its axis.
std::array<Eigen::Matrix3d, 5> CubeFaces() {
  auto face = [](const Eigen::Vector3d& x, const Eigen::Vector3d& z) {
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(1) = z.cross(x);
    R.col(2) = z;
    return R;
  };
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  return {face(X, Z), face(-Z, X), face(Z, -X), face(X, Y), face(X, -Y)};
}

}  // namespace

bool IsCahvFamily(const RigOptions& rig) { return rig.camera_model == "cahvor" || rig.camera_model == "cahvore"; }

Rigid3d LeftCameraInBody(const RigOptions& o) {
  Eigen::Matrix3d R0;
  R0 << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Rigid3d T_body_left = Rigid3d::Identity();
  T_body_left.linear() = Eigen::AngleAxisd(o.pitch_down_deg * kDegToRad, Eigen::Vector3d::UnitY()) * R0;
  T_body_left.translation() = Eigen::Vector3d(o.position_body_m[0], o.position_body_m[1], o.position_body_m[2]);
  return T_body_left;
}

CahvModel EyeModelInCameraFrame(const RigOptions& rig) {
  if (!IsCahvFamily(rig)) throw InputError("camera_model '" + rig.camera_model + "' is not of the CAHV family");
  const double linearity = LinearityOf(rig);
  const double half_field_rad = 0.5 * rig.hfov_deg * kDegToRad;
  if (!(linearity * half_field_rad < 0.99 * M_PI / 2))
    throw InputError("hfov_deg is beyond the projection's field (P * theta must stay below 90 deg)");
  // Along the horizontal through the centre, x - hc = hs (1 + mu(chi)) chi (O = A): the image's
  // edges (half a pixel beyond the outer pixels' centres) are then hfov_deg / 2 off the axis.
  const Eigen::Vector3d R(rig.cahv_r[0], rig.cahv_r[1], rig.cahv_r[2]);
  const double chi = ChiOfFieldAngle(linearity, half_field_rad);
  const double radial = (1 + R[0] + chi * chi * (R[1] + R[2] * chi * chi)) * chi;
  if (!(radial > 0)) throw InputError("cahv_r makes the image's edge map inside out (1 + mu <= 0)");
  const double hs = 0.5 * rig.width / radial;
  CahvModel m;
  m.type = rig.camera_model == "cahvor" ? CahvModelType::kCahvor : CahvModelType::kCahvore;
  m.width = rig.width;
  m.height = rig.height;
  m.C = Eigen::Vector3d::Zero();
  m.A = Eigen::Vector3d::UnitZ();
  m.H = Eigen::Vector3d(hs, 0, 0.5 * (rig.width - 1));
  m.V = Eigen::Vector3d(0, hs, 0.5 * (rig.height - 1));
  m.O = m.A;
  m.R = R;
  if (m.type == CahvModelType::kCahvore) {
    m.E = Eigen::Vector3d::Zero();  // the pupil stays at C: rendering from one centre is exact
    m.cahvore_type = static_cast<CahvoreType>(rig.cahvore_type);
    m.linearity = rig.cahvore_type == 3 ? rig.cahvore_linearity : 1.0;  // as CahvModelFromJson reads it back
  }
  const CahvCamera camera(m);
  double corner_theta = 0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(rig.width - 1.0, rig.height - 1.0)})
    corner_theta = std::max(corner_theta, AngleBetween(camera.Ray(corner).direction, m.A));
  if (!(corner_theta < kMaxCornerFieldDeg * kDegToRad))
    throw InputError("the image's corners look " + std::to_string(static_cast<int>(kMaxCornerFieldDeg)) +
                     " deg or more off the axis (lower hfov_deg or make the image squarer)");
  // The radial map chi -> chi (1 + mu(chi)) must rise out to the corners, and every border pixel's
  // ray project back to it.
  const double corner_chi = ChiOfFieldAngle(linearity, corner_theta);
  for (int k = 1; k <= 64; ++k) {
    const double c = corner_chi * k / 64;
    if (!(1 + R[0] + c * c * (3 * R[1] + 5 * R[2] * c * c) > 0))
      throw InputError("cahv_r folds the image before its corners (the radial distortion turns back)");
  }
  const int steps = 16;
  for (int k = 0; k <= steps; ++k) {
    const double x = (rig.width - 1.0) * k / steps, y = (rig.height - 1.0) * k / steps;
    for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(x, 0), Eigen::Vector2d(x, rig.height - 1.0),
                                         Eigen::Vector2d(0, y), Eigen::Vector2d(rig.width - 1.0, y)}) {
      const PixelRay ray = camera.Ray(pixel);
      const auto back = camera.Project(ray.origin + ray.direction);
      if (!back || (*back - pixel).norm() > 1e-3)
        throw InputError("cahv_r folds the image (a border pixel's ray does not project back to it)");
    }
  }
  return m;
}

CahvEyeModels EyeModelsInBody(const RigOptions& rig) {
  const CahvModel camera = EyeModelInCameraFrame(rig);
  const Rigid3d T_body_left = LeftCameraInBody(rig);
  Rigid3d T_left_right = Rigid3d::Identity();
  T_left_right.translation() = Eigen::Vector3d(rig.baseline_m, 0, 0);
  return {TransformCahvModel(camera, T_body_left), TransformCahvModel(camera, T_body_left * T_left_right)};
}

CahvEyeRenderer::CahvEyeRenderer(const CahvModel& model_camera, double oversample)
    : model_(model_camera), oversample_(oversample) {
  const CahvCamera camera(model_camera);
  const int width = model_camera.width, height = model_camera.height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  std::vector<Eigen::Vector3d> rays(n);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) rays[static_cast<std::size_t>(v) * width + u] = camera.Ray(Eigen::Vector2d(u, v)).direction;
  field_.width = width;
  field_.height = height;
  field_.ray_camera.resize(n);
  for (std::size_t k = 0; k < n; ++k) field_.ray_camera[k] = rays[k].cast<float>();

  // Each ray goes to the face it is most nearly along. The faces' focal length puts neighbouring
  // output pixels at least `oversample` face pixels apart (in the face of the first of the two).
  const std::array<Eigen::Matrix3d, 5> cube = CubeFaces();
  std::vector<int> face_of(n);
  std::vector<Eigen::Vector3d> in_face(n);
  for (std::size_t k = 0; k < n; ++k) {
    int best = 0;
    for (int f = 1; f < 5; ++f)
      if (cube[f].col(2).dot(rays[k]) > cube[best].col(2).dot(rays[k])) best = f;
    face_of[k] = best;
    in_face[k] = cube[best].transpose() * rays[k];
  }
  double min_step = 1e300;  // face image-plane units (f = 1) between neighbouring output pixels
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * width + u;
      const Eigen::Vector2d here = in_face[k].head<2>() / in_face[k].z();
      for (const std::size_t other : {u + 1 < width ? k + 1 : k - 1, v + 1 < height ? k + width : k - width}) {
        const Eigen::Vector3d q = cube[face_of[k]].transpose() * rays[other];
        if (q.z() > 0) min_step = std::min(min_step, (q.head<2>() / q.z() - here).norm());
      }
    }
  }
  const double focal_needed = 1 / min_step;
  face_focal_px_ = oversample * focal_needed;
  // Crop each face to its pixels plus a margin: bilinear sampling needs one face pixel beyond, and
  // the rasteriser drops triangles with a vertex half the view's size outside it, so a margin of
  // 0.05 f keeps every triangle that reaches the pixels (cells of 1 post at 10 posts' distance).
  const int margin = std::max(2, static_cast<int>(std::ceil(0.05 * face_focal_px_)));
  samples_.resize(n);
  for (int f = 0; f < 5; ++f) {
    double u_min = 1e300, u_max = -1e300, v_min = 1e300, v_max = -1e300;
    Face face;
    face.R_camera_face = cube[f];
    for (std::size_t k = 0; k < n; ++k) {
      if (face_of[k] != f) continue;
      const double x = face_focal_px_ * in_face[k].x() / in_face[k].z();
      const double y = face_focal_px_ * in_face[k].y() / in_face[k].z();
      u_min = std::min(u_min, x);
      u_max = std::max(u_max, x);
      v_min = std::min(v_min, y);
      v_max = std::max(v_max, y);
      face.pixels.push_back(static_cast<std::int32_t>(k));
    }
    if (face.pixels.empty()) continue;
    const double x0 = std::floor(u_min) - margin, y0 = std::floor(v_min) - margin;
    PinholeIntrinsics& in = face.intrinsics;
    in.fx = in.fy = face_focal_px_;
    in.cx = -x0;
    in.cy = -y0;
    in.width = static_cast<int>(std::ceil(u_max) - x0) + 1 + margin;
    in.height = static_cast<int>(std::ceil(v_max) - y0) + 1 + margin;
    for (const std::int32_t k : face.pixels) {
      const Eigen::Vector3d& d = in_face[static_cast<std::size_t>(k)];
      Sample& s = samples_[static_cast<std::size_t>(k)];
      s.u = static_cast<float>(in.fx * d.x() / d.z() + in.cx);
      s.v = static_cast<float>(in.fy * d.y() / d.z() + in.cy);
      s.depth_factor = static_cast<float>(rays[static_cast<std::size_t>(k)].z() / d.z());
    }
    faces_.push_back(std::move(face));
  }
}

std::vector<CameraView> CahvEyeRenderer::Faces(const Rigid3d& T_site_camera) const {
  std::vector<CameraView> views;
  for (const Face& face : faces_) {
    Rigid3d T_camera_face = Rigid3d::Identity();
    T_camera_face.linear() = face.R_camera_face;
    views.push_back({face.intrinsics, T_site_camera * T_camera_face});
  }
  return views;
}

RenderedView CahvEyeRenderer::Render(const Terrain& terrain, const FineTexture& texture, const Rigid3d& T_site_camera,
                                     const Eigen::Vector3d& lod_reference_site, const RenderSettings& settings) const {
  const int width = model_.width, height = model_.height;
  RenderedView out;
  out.radiance.create(height, width, CV_32F);
  out.depth_m.create(height, width, CV_32F);
  out.label.create(height, width, CV_8U);
  // The faces' mesh cells and texture filter span the output pixel (oversample face pixels), as a
  // pinhole rig's span its pixel: the resampled image matches the pinhole rigs' detail.
  RenderSettings face_settings = settings;
  face_settings.lod_pixels_per_cell = settings.lod_pixels_per_cell * oversample_;
  face_settings.footprint_scale = settings.footprint_scale * oversample_;
  face_settings.keep_rock_ids = true;
  const std::vector<CameraView> views = Faces(T_site_camera);
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    // One face at a time: only its pixels are written, so the faces never coexist in memory.
    const RenderedView face = RenderView(terrain, texture, views[f], lod_reference_site, face_settings);
    const int fw = face.radiance.cols, fh = face.radiance.rows;
    auto inverse_depth = [&](int x, int y) {
      const float z = face.depth_m.at<float>(y, x);
      return z > 0 ? 1.0 / z : 0.0;
    };
    for (const std::int32_t k : faces_[f].pixels) {
      const Sample& s = samples_[static_cast<std::size_t>(k)];
      const int u = k % width, v = k / width;
      const int x0 = static_cast<int>(std::floor(s.u)), y0 = static_cast<int>(std::floor(s.v));
      const float a = s.u - static_cast<float>(x0), b = s.v - static_cast<float>(y0);
      const cv::Mat& r = face.radiance;
      out.radiance.at<float>(v, u) = (1 - b) * ((1 - a) * r.at<float>(y0, x0) + a * r.at<float>(y0, x0 + 1)) +
                                     b * ((1 - a) * r.at<float>(y0 + 1, x0) + a * r.at<float>(y0 + 1, x0 + 1));
      const int xn = std::clamp(static_cast<int>(std::lround(s.u)), 1, fw - 2);
      const int yn = std::clamp(static_cast<int>(std::lround(s.v)), 1, fh - 2);
      out.label.at<std::uint8_t>(v, u) = face.label.at<std::uint8_t>(yn, xn);
      const std::int64_t rock = face.rock_id[static_cast<std::size_t>(yn) * fw + xn];
      if (rock >= 0) ++out.rock_pixels[rock];
      const double inv = inverse_depth(xn, yn);
      if (inv <= 0) {
        out.depth_m.at<float>(v, u) = 0;
        continue;
      }
      // The nearest face pixel's surface, carried to the ray's sub-pixel position by the inverse
      // depth's slope on the side that stays on that surface (1/z is affine on a planar facet, so
      // this is exact inside one; one-sided so that an occlusion edge does not blend two surfaces).
      auto slope = [&](double before, double after) {
        const double back = before > 0 ? inv - before : 1e300, ahead = after > 0 ? after - inv : 1e300;
        const double g = std::abs(back) < std::abs(ahead) ? back : ahead;
        return std::abs(g) <= kSameSurfaceJump * inv ? g : 0.0;
      };
      const double gu = slope(inverse_depth(xn - 1, yn), inverse_depth(xn + 1, yn));
      const double gv = slope(inverse_depth(xn, yn - 1), inverse_depth(xn, yn + 1));
      const double inv_at_ray = inv + gu * (s.u - xn) + gv * (s.v - yn);
      out.depth_m.at<float>(v, u) = static_cast<float>(s.depth_factor / inv_at_ray);
    }
  }
  return out;
}

}  // namespace rovernav::sim
