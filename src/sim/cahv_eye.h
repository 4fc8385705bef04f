#pragma once
// CAHV-family eyes of the simulator's rigs (RigOptions::camera_model "cahvor" or "cahvore"): their
// models, and their rendering through the ideal-pinhole rasteriser (renderer.h). A fisheye's field
// (a Hazcam's corners look ~80 degrees off axis) fits no single pinhole, so an eye is rendered into
// up to five cube faces around its axis from its centre C and every output pixel's ray is looked
// up in the face it falls in (docs/cameras.md, "The simulator's CAHV-family eyes").
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/cahv.h"
#include "geometry/camera.h"
#include "geometry/transform.h"
#include "sim/renderer.h"
#include "sim/sensor.h"
#include "sim/sim_options.h"

namespace rovernav::sim {

// camera_model is "cahvor" or "cahvore".
bool IsCahvFamily(const RigOptions& rig);

// T_body_camera of a rig's left eye (pinhole or CAHV): x right = -y body, y down = -z body,
// z forward = x body, pitched down about the body's y (left) axis, at position_body_m.
Rigid3d LeftCameraInBody(const RigOptions& rig);

// The eye's model in its own optical frame (C = 0, A = +z, H' = +x, V' = +y): principal point at
// the image centre, square pixels scaled so that the field angle across the image's width (edge
// to edge) is hfov_deg, O = A, R = cahv_r; CAHVORE with T = cahvore_type, P = cahvore_linearity
// and E = 0. E = 0 keeps the entrance pupil at C for every field angle, so that rendering the
// scene from the one centre C is exact for every pixel (a moving pupil would need a centre per
// field angle). Throws InputError when the radial terms fold the image (a border pixel's ray does
// not project back to it) or a corner looks 89 degrees or more off the axis.
CahvModel EyeModelInCameraFrame(const RigOptions& rig);

// The left and right eyes' models in the body frame (x forward, y left, z up): the camera-frame
// model moved by LeftCameraInBody, the right one translated by baseline_m along the camera's x.
struct CahvEyeModels {
  CahvModel left_body, right_body;
};
CahvEyeModels EyeModelsInBody(const RigOptions& rig);

// Renders a CAHV-family eye (either eye of a rig: both have the same model in their own frame).
// Built once per rig: the per-pixel rays and their places in the faces are fixed.
class CahvEyeRenderer {
 public:
  // model_camera: EyeModelInCameraFrame's (C = 0, E = 0). oversample: the faces' focal length is
  // such that their pixels are at least this many times finer than the output's, in every
  // direction and at every pixel.
  CahvEyeRenderer(const CahvModel& model_camera, double oversample);

  // The pinhole faces of an eye at T_site_camera (its optical frame), cropped to the output's field.
  std::vector<CameraView> Faces(const Rigid3d& T_site_camera) const;
  // radiance (bilinear in the face), label (nearest) and rock_pixels per pixel of the CAHV image;
  // depth_m = the surface point's coordinate along A from C (the z of CameraFrameOf), 0 for sky.
  // The faces' tiles (TilesForView of Faces) must be shaded. Thread-safe.
  RenderedView Render(const Terrain& terrain, const FineTexture& texture, const Rigid3d& T_site_camera,
                      const Eigen::Vector3d& lod_reference_site, const RenderSettings& settings) const;

  const PixelField& field() const { return field_; }  // the output pixels' rays, for FormImage
  double face_focal_px() const { return face_focal_px_; }
  int face_count() const { return static_cast<int>(faces_.size()); }

 private:
  struct Face {
    Eigen::Matrix3d R_camera_face;
    PinholeIntrinsics intrinsics;
    std::vector<std::int32_t> pixels;  // output pixels (row-major index) whose ray falls in this face
  };
  struct Sample {
    float u = 0, v = 0;         // the ray's pixel in its face
    float depth_factor = 1;     // coordinate along A / z in the face, along the ray
  };
  CahvModel model_;
  double oversample_;
  PixelField field_;
  std::vector<Face> faces_;
  std::vector<Sample> samples_;  // per output pixel
  double face_focal_px_ = 0;
};

}  // namespace rovernav::sim
