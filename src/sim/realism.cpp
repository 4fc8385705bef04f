#include "sim/realism.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.h"
#include "core/robust_stats.h"

namespace rovernav::sim {

namespace fs = std::filesystem;

namespace {

constexpr std::streamoff kPdsImageOffset = 45056;
constexpr int kPdsSize = 1024;
constexpr double kHarrisThreshold = 2e-4;

double Percentile(std::vector<float> values, double p) {
  return values.empty() ? 0 : QuantileInPlace(values, std::clamp(p, 0.0, 1.0), QuantileRank::kFloor);
}

}  // namespace

cv::Mat LoadGrey(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  cv::Mat out;
  if (ext == ".img") {
    std::ifstream in(path, std::ios::binary);
    in.seekg(kPdsImageOffset);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(kPdsSize) * kPdsSize * 2);
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!in) throw InputError(path.string() + ": truncated PDS3 image");
    out.create(kPdsSize, kPdsSize, CV_32F);
    for (int k = 0; k < kPdsSize * kPdsSize; ++k)
      out.at<float>(k / kPdsSize, k % kPdsSize) = static_cast<float>((bytes[2 * k] << 8) | bytes[2 * k + 1]);
    return out;
  }
  cv::Mat raw = cv::imread(path.string(), cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH);
  if (raw.empty()) throw InputError(path.string() + ": cannot read image");
  raw.convertTo(out, CV_32F);
  return out;
}

ImageStatistics MeasureImage(const cv::Mat& grey_in) {
  cv::Mat grey;
  grey_in.convertTo(grey, CV_32F);
  const cv::Mat region = grey(cv::Rect(0, grey.rows / 2, grey.cols, grey.rows - grey.rows / 2)).clone();
  const double mean = std::max(1e-6, cv::mean(region)[0]);
  cv::Mat norm = region * (0.5 / mean);
  ImageStatistics s;

  // Power spectrum of the central square (Hann window), radially averaged.
  const int n = cv::getOptimalDFTSize(std::min(norm.rows, norm.cols)) == std::min(norm.rows, norm.cols)
                    ? std::min(norm.rows, norm.cols)
                    : std::min(norm.rows, norm.cols) & ~1;
  cv::Mat square = norm(cv::Rect((norm.cols - n) / 2, (norm.rows - n) / 2, n, n)).clone();
  square -= cv::mean(square)[0];
  cv::Mat window;
  cv::createHanningWindow(window, square.size(), CV_32F);
  cv::Mat spectrum;
  cv::dft(square.mul(window), spectrum, cv::DFT_COMPLEX_OUTPUT);
  std::vector<double> power(static_cast<std::size_t>(n / 2), 0.0), count(static_cast<std::size_t>(n / 2), 0.0);
  for (int v = 0; v < n; ++v) {
    for (int u = 0; u < n; ++u) {
      const int fu = u <= n / 2 ? u : u - n, fv = v <= n / 2 ? v : v - n;
      const auto r = static_cast<std::size_t>(std::lround(std::hypot(fu, fv)));
      if (r == 0 || r >= power.size()) continue;
      const cv::Vec2f c = spectrum.at<cv::Vec2f>(v, u);
      power[r] += c[0] * c[0] + c[1] * c[1];
      count[r] += 1;
    }
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
  for (std::size_t r = 1; r < power.size(); ++r) {
    const double f = static_cast<double>(r) / n;
    if (f < 0.02 || f > 0.25 || count[r] == 0) continue;
    const double x = std::log(f), y = std::log(power[r] / count[r] + 1e-30);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    m += 1;
  }
  s.spectrum_slope = (m * sxy - sx * sy) / std::max(1e-12, m * sxx - sx * sx);

  // Gradient magnitudes relative to the mean intensity.
  cv::Mat gx, gy, mag;
  cv::Sobel(norm, gx, CV_32F, 1, 0, 3, 0.125);
  cv::Sobel(norm, gy, CV_32F, 0, 1, 3, 0.125);
  cv::magnitude(gx, gy, mag);
  std::vector<float> g(mag.begin<float>(), mag.end<float>());
  s.gradient_median = Percentile(g, 0.5) / 0.5;
  s.gradient_p90 = Percentile(g, 0.9) / 0.5;

  // Harris corners at a fixed threshold, 3x3 local maxima.
  cv::Mat harris;
  cv::cornerHarris(norm, harris, 3, 3, 0.04);
  cv::Mat dilated;
  cv::dilate(harris, dilated, cv::Mat());
  int corners = 0;
  for (int v = 1; v + 1 < harris.rows; ++v)
    for (int u = 1; u + 1 < harris.cols; ++u) {
      const float h = harris.at<float>(v, u);
      if (h > kHarrisThreshold && h >= dilated.at<float>(v, u)) ++corners;
    }
  s.corners_per_100x100 = corners * 1e4 / (static_cast<double>(harris.rows) * harris.cols);

  std::vector<float> values(region.begin<float>(), region.end<float>());
  const double median = std::max(1e-6, Percentile(values, 0.5));
  s.intensity_spread = (Percentile(values, 0.95) - Percentile(values, 0.05)) / median;
  return s;
}

std::vector<fs::path> FindImages(const fs::path& dir, const std::string& name_filter) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".img" && ext != ".png" && ext != ".jpg") continue;
    if (!name_filter.empty() && entry.path().string().find(name_filter) == std::string::npos) continue;
    out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string RealismTable(const std::vector<std::pair<std::string, std::vector<fs::path>>>& groups) {
  std::ostringstream t;
  t << std::fixed << std::setprecision(2);
  t << "| images | n | spectrum slope | gradient median | gradient p90 | Harris corners / 100x100 px | "
       "intensity spread (p95-p5)/median |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [label, paths] : groups) {
    ImageStatistics mean;
    int count = 0;
    for (const fs::path& p : paths) {
      const cv::Mat grey = LoadGrey(p);
      if (grey.rows < 256 || grey.cols < 256) continue;  // skips the 64x64 sample crops
      const ImageStatistics s = MeasureImage(grey);
      mean.spectrum_slope += s.spectrum_slope;
      mean.gradient_median += s.gradient_median;
      mean.gradient_p90 += s.gradient_p90;
      mean.corners_per_100x100 += s.corners_per_100x100;
      mean.intensity_spread += s.intensity_spread;
      ++count;
    }
    if (count == 0) continue;
    t << "| " << label << " | " << count << " | " << mean.spectrum_slope / count << " | "
      << std::setprecision(3) << mean.gradient_median / count << " | " << mean.gradient_p90 / count << " | "
      << std::setprecision(1) << mean.corners_per_100x100 / count << " | " << std::setprecision(2)
      << mean.intensity_spread / count << " |\n";
  }
  return t.str();
}

}  // namespace rovernav::sim
