#pragma once
// Linearization of a CAHV / CAHVOR / CAHVORE stereo pair to a common, epipolar-aligned CAHV pair
// (Gennery's linearization, the approach of JPL's cmod_cahvor_warp_models / cmod_cahvore_warp_models
// used by the missions' stereo ground processing): both output models share A, H and V and differ
// only in C, with A and V perpendicular to the baseline, so a 3-D point images on the same row in
// both. Images are warped with cv::remap through maps from the rectified pixel to the original one.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "geometry/cahv.h"
#include "geometry/stereo_rig.h"

namespace rovernav {

struct CahvLinearizationOptions {
  int width = 0;         // rectified image size, px; 0: the left model's
  int height = 0;
  double scale_px = 0;   // focal length hs = vs of the rectified pair, px; 0: mean of the inputs' hs, vs
  double keep_fraction = 0;  // (0, 1]: instead of scale_px, the largest focal length that keeps the
                             // central keep_fraction (of width and height) of both input images
                             // inside the rectified image (JPL's warp fits the field of view likewise)
  double range_m = 2;    // distance along a rectified ray at which the original model is sampled: a
                         // CAHVORE pupil moves, so the warp is exact at this distance and off by the
                         // pupil's parallax, ~|1/d - 1/range_m|, elsewhere (docs/cameras.md); 2 m
                         // halves the worst case over 1 m .. infinity, a Hazcam's working range
  std::string Validate() const;  // empty when valid
};

struct RectifiedCahvPair {
  CahvModel left;   // CAHV, in the inputs' reference frame
  CahvModel right;  // the same A, H, V; C of the right input
  double range_m = 2;
};

// Throws InputError when a model is invalid, the models are not in one frame with the right camera
// to the right of the left (baseline along +H' of the left model), or the options are invalid.
RectifiedCahvPair LinearizeStereoPair(const CahvModel& left, const CahvModel& right,
                                      const CahvLinearizationOptions& options = {});

// The pixel of the original image that rectified pixel shows: the rectified ray from C, sampled
// range_m along it, projected by the original model. nullopt where the original does not see it.
std::optional<Eigen::Vector2d> OriginalPixelOf(const CahvCamera& original, const CahvModel& rectified,
                                               const Eigen::Vector2d& rectified_pixel, double range_m);

// cv::remap maps (CV_32FC1, the rectified size) of OriginalPixelOf; -1 where it is nullopt or
// outside the original image, so BORDER_CONSTANT fills those pixels.
struct RemapMaps {
  cv::Mat map_x;
  cv::Mat map_y;
};
RemapMaps BuildRemapMaps(const CahvModel& original, const CahvModel& rectified, double range_m);

// The rectified pair as the project's pinhole StereoRig: fx = hs, fy = vs, (cx, cy) = (hc, vc), no
// distortion, p_right = p_left - (baseline, 0, 0); T_body_left is the rectified left camera frame
// (CameraFrameOf) carried into the body frame by T_body_reference (site_frames.h's T_body_rover()
// for models labelled in the mission's ROVER frame).
StereoRig ToPinholeStereoRig(const RectifiedCahvPair& pair, const std::string& name,
                             const Rigid3d& T_body_reference);

// The rig of two CAHV-family cameras labelled in the body frame: their linearized pair (default
// options) as the pinhole StereoRig the stages run on, the models kept in left_model and
// right_model. Throws InputError as LinearizeStereoPair does, or when the sizes differ.
StereoRig CahvStereoRig(const std::string& name, const CahvModel& left_body, const CahvModel& right_body);

// Warps a rig's images into the pair its pinhole intrinsics describe: a pinhole rig's images as
// they are, a CAHV-family rig's through the linearization's remap (bilinear; 0 where the
// original camera does not see). Built once per stage run: the maps are the expensive part.
class StereoRectifier {
 public:
  explicit StereoRectifier(const StereoRig& rig);
  bool warps() const { return !left_.map_x.empty(); }
  cv::Mat Left(const cv::Mat& image) const { return Warp(image, left_); }
  cv::Mat Right(const cv::Mat& image) const { return Warp(image, right_); }

 private:
  static cv::Mat Warp(const cv::Mat& image, const RemapMaps& maps);
  RemapMaps left_, right_;
};

}  // namespace rovernav
