#pragma once
// Image formation: radiance -> 8-bit DN with exposure, vignetting, veiling glare, optics blur,
// shot and read noise (seeded per image).
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/camera.h"
#include "sim/sim_options.h"

namespace rovernav::sim {

struct ExposureSettings {
  double reference_radiance = 0.05;  // radiance that maps to kReferenceDn at gain 1, exposure 1
  double exposure = 1.0;             // relative exposure of this image
  Eigen::Vector3d sun_camera{0, 0, 1};  // unit direction toward the sun in the camera frame
  std::uint64_t noise_seed = 0;
};

inline constexpr double kReferenceDn = 105.0;

// The field of a camera that is no pinhole (a CAHV-family eye): per pixel, row-major, the unit
// ray in its optical frame (x right, y down, z forward).
struct PixelField {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> ray_camera;
};

// CV_8U image from a CV_32F radiance image of an ideal pinhole: vignetting 1 - v r^2 / r_max^2
// in normalised image coordinates.
cv::Mat FormImage(const cv::Mat& radiance, const PinholeIntrinsics& intrinsics, const ImagingOptions& imaging,
                  const ExposureSettings& exposure);
// The same for a camera of any field: vignetting 1 - v theta^2 / theta_max^2 by the field angle
// theta (a fisheye's corners are too far off axis for the pinhole's tan theta).
cv::Mat FormImage(const cv::Mat& radiance, const PixelField& field, const ImagingOptions& imaging,
                  const ExposureSettings& exposure);

}  // namespace rovernav::sim
