#include "io/orbital_image.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/robust_stats.h"

namespace rovernav::io {

cv::Mat OrbitalImage8(const cv::Mat& pixels) {
  if (pixels.depth() == CV_8U) return pixels;
  cv::Mat grey;
  if (pixels.channels() == 3) {
    cv::Mat f;
    pixels.convertTo(f, CV_32F);
    cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
  } else {
    pixels.convertTo(grey, CV_32F);
  }
  std::vector<float> valid;
  valid.reserve(grey.total());
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const float v = grey.at<float>(y, x);
      if (std::isfinite(v) && v > -1e30f) valid.push_back(v);  // ISIS special pixels are huge negatives
    }
  if (valid.empty()) return cv::Mat::zeros(grey.size(), CV_8U);
  auto pct = [&](double p) {
    std::vector<float> v = valid;
    return QuantileInPlace(v, p, QuantileRank::kFloor);
  };
  const float lo = pct(0.01), hi = std::max(pct(0.99), lo + 1e-6f);
  cv::Mat out(grey.size(), CV_8U);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const float v = grey.at<float>(y, x);
      out.at<std::uint8_t>(y, x) = std::isfinite(v) && v > -1e30f ? cv::saturate_cast<std::uint8_t>(255.0 * (v - lo) / (hi - lo)) : 0;
    }
  return out;
}

std::optional<double> SampleDem(const cv::Mat& dem, const GeoTransform& dem_geo, double x, double y) {
  const Eigen::Vector2d post = dem_geo.PixelOfProjected(x, y);
  double col = post.x(), row = post.y();
  if (!(col >= -0.5 && row >= -0.5 && col <= dem.cols - 0.5 && row <= dem.rows - 0.5)) return std::nullopt;
  col = std::clamp(col, 0.0, dem.cols - 1.0);
  row = std::clamp(row, 0.0, dem.rows - 1.0);
  const int c0 = std::min(static_cast<int>(col), dem.cols - 2 < 0 ? 0 : dem.cols - 2);
  const int r0 = std::min(static_cast<int>(row), dem.rows - 2 < 0 ? 0 : dem.rows - 2);
  const int c1 = std::min(c0 + 1, dem.cols - 1), r1 = std::min(r0 + 1, dem.rows - 1);
  const double fc = col - c0, fr = row - r0;
  const double z[4] = {dem.at<float>(r0, c0), dem.at<float>(r0, c1), dem.at<float>(r1, c0), dem.at<float>(r1, c1)};
  for (double v : z)
    if (!std::isfinite(v) || v < -1e4) return std::nullopt;  // no-data post
  return (1 - fr) * ((1 - fc) * z[0] + fc * z[1]) + fr * ((1 - fc) * z[2] + fc * z[3]);
}

}  // namespace rovernav::io
