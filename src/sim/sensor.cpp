#include "sim/sensor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

namespace rovernav::sim {

namespace {

// Exposure, vignetting and glare, then blur and noise. pixel(u, v, want_ray, &r2, &ray) gives the
// squared field measure that vignetting scales (r_max2 at the corners) and, if asked, the unit ray.
template <typename PixelOptics>
cv::Mat FormImageWith(const cv::Mat& radiance, double r_max2, const PixelOptics& pixel, const ImagingOptions& imaging,
                      const ExposureSettings& exposure) {
  cv::Mat dn(radiance.size(), CV_32F);
  const double scale = kReferenceDn * imaging.gain * exposure.exposure / exposure.reference_radiance;
  for (int v = 0; v < radiance.rows; ++v) {
    for (int u = 0; u < radiance.cols; ++u) {
      double r2 = 0;
      Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();  // set by pixel() when glare needs it
      pixel(u, v, imaging.glare > 0, &r2, &ray);
      double value = scale * radiance.at<float>(v, u) * (1 - imaging.vignetting * r2 / r_max2);
      if (imaging.glare > 0) {
        // Veiling glare: a uniform part plus a halo toward the sun (which may be outside the frame).
        const double toward = std::max(0.0, ray.dot(exposure.sun_camera));
        value += 255.0 * imaging.glare * (0.35 + 0.65 * std::pow(toward, 6));
      }
      dn.at<float>(v, u) = static_cast<float>(value);
    }
  }
  if (imaging.blur_sigma_px > 0.05) {
    cv::GaussianBlur(dn, dn, cv::Size(0, 0), imaging.blur_sigma_px, imaging.blur_sigma_px, cv::BORDER_REFLECT);
  }
  std::mt19937_64 rng(exposure.noise_seed);
  std::normal_distribution<float> normal(0, 1);
  cv::Mat out(radiance.size(), CV_8U);
  const float read2 = static_cast<float>(imaging.noise_sigma_dn * imaging.noise_sigma_dn);
  const float shot2 = static_cast<float>(imaging.shot_noise * imaging.shot_noise);
  for (int v = 0; v < dn.rows; ++v) {
    for (int u = 0; u < dn.cols; ++u) {
      const float value = dn.at<float>(v, u);
      const float sigma = std::sqrt(read2 + shot2 * std::max(0.f, value));
      out.at<std::uint8_t>(v, u) = cv::saturate_cast<std::uint8_t>(std::lround(value + sigma * normal(rng)));
    }
  }
  return out;
}

}  // namespace

cv::Mat FormImage(const cv::Mat& radiance, const PinholeIntrinsics& in, const ImagingOptions& imaging,
                  const ExposureSettings& exposure) {
  const double r_max2 = (in.cx * in.cx + in.cy * in.cy) / (in.fx * in.fx);
  auto pixel = [&in](int u, int v, bool want_ray, double* r2, Eigen::Vector3d* ray) {
    const double x = (u - in.cx) / in.fx, y = (v - in.cy) / in.fy;
    *r2 = x * x + y * y;
    if (want_ray) *ray = Eigen::Vector3d(x, y, 1).normalized();
  };
  return FormImageWith(radiance, r_max2, pixel, imaging, exposure);
}

cv::Mat FormImage(const cv::Mat& radiance, const PixelField& field, const ImagingOptions& imaging,
                  const ExposureSettings& exposure) {
  if (field.width != radiance.cols || field.height != radiance.rows ||
      field.ray_camera.size() != static_cast<std::size_t>(field.width) * field.height)
    throw std::invalid_argument("FormImage: the pixel field is not the radiance image's size");
  std::vector<double> theta2(field.ray_camera.size());
  double theta_max2 = 1e-12;
  for (std::size_t k = 0; k < theta2.size(); ++k) {
    const Eigen::Vector3d ray = field.ray_camera[k].cast<double>();
    const double theta = std::atan2(ray.head<2>().norm(), ray.z());
    theta2[k] = theta * theta;
    theta_max2 = std::max(theta_max2, theta2[k]);
  }
  auto pixel = [&](int u, int v, bool want_ray, double* r2, Eigen::Vector3d* ray) {
    const std::size_t k = static_cast<std::size_t>(v) * field.width + u;
    *r2 = theta2[k];
    if (want_ray) *ray = field.ray_camera[k].cast<double>().normalized();
  };
  return FormImageWith(radiance, theta_max2, pixel, imaging, exposure);
}

}  // namespace rovernav::sim
