#include "roi/saliency.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace rovernav::roi {
namespace {

// Equilibrium of the chain with weights w(i->j) = a(i, j) * dist(i, j), column-normalised.
cv::Mat Equilibrium(const cv::Mat& weights, int iterations) {
  cv::Mat w = weights.clone();
  for (int j = 0; j < w.cols; ++j) {
    const double s = cv::sum(w.col(j))[0];
    if (s > 0) w.col(j) /= s;
  }
  cv::Mat p(w.rows, 1, CV_32F, cv::Scalar(1.0 / w.rows));
  for (int i = 0; i < iterations; ++i) {
    p = w * p;
    const double s = cv::sum(p)[0];
    if (s > 0) p /= s;
  }
  return p;
}

cv::Mat ActivateAndNormalise(const cv::Mat& feature, const cv::Mat& distance_weight, int iterations) {
  const int n = feature.rows * feature.cols;
  const cv::Mat f = feature.reshape(1, n);
  cv::Mat w(n, n, CV_32F);
  for (int i = 0; i < n; ++i) {
    const float fi = std::log(f.at<float>(i) + 1e-4f);
    for (int j = 0; j < n; ++j)
      w.at<float>(j, i) = std::abs(fi - std::log(f.at<float>(j) + 1e-4f)) * distance_weight.at<float>(j, i);
  }
  const cv::Mat activation = Equilibrium(w, iterations);
  // Normalisation chain: mass flows towards nodes of high activation.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) w.at<float>(j, i) = activation.at<float>(j) * distance_weight.at<float>(j, i);
  return Equilibrium(w, iterations).reshape(1, feature.rows);
}

}  // namespace

std::string SaliencyOptions::Validate() const {
  if (grid_cols < 4 || grid_cols > 64) return "grid_cols must be in [4, 64]";
  if (!(sigma_fraction > 0)) return "sigma_fraction must be > 0";
  if (iterations < 1) return "iterations must be >= 1";
  if (!(n_sigma > 0)) return "n_sigma must be > 0";
  return "";
}

cv::Mat GraphSaliency(const cv::Mat& grey8, const SaliencyOptions& o) {
  CV_Assert(grey8.type() == CV_8U);
  const int cols = o.grid_cols;
  const int rows = std::max(4, static_cast<int>(std::lround(cols * static_cast<double>(grey8.rows) / grey8.cols)));
  cv::Mat g32;
  grey8.convertTo(g32, CV_32F, 1.0 / 255.0);
  // Feature maps at the coarse scale: intensity and orientation energy at 0, 45, 90, 135 deg.
  std::vector<cv::Mat> features;
  cv::Mat coarse;
  cv::resize(g32, coarse, cv::Size(cols, rows), 0, 0, cv::INTER_AREA);
  features.push_back(coarse);
  const double sigma_px = std::max(1.0, grey8.cols / (2.0 * cols));
  const int k = 2 * static_cast<int>(std::ceil(2.5 * sigma_px)) + 1;
  for (int t = 0; t < 4; ++t) {
    const cv::Mat kernel = cv::getGaborKernel(cv::Size(k, k), sigma_px, CV_PI * t / 4, 2 * sigma_px, 1.0, 0, CV_32F);
    cv::Mat response, energy;
    cv::filter2D(g32, response, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
    cv::resize(cv::abs(response), energy, cv::Size(cols, rows), 0, 0, cv::INTER_AREA);
    features.push_back(energy);
  }
  const int n = rows * cols;
  const double sigma = o.sigma_fraction * cols;
  cv::Mat distance_weight(n, n, CV_32F);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double dx = i % cols - j % cols, dy = i / cols - j / cols;
      distance_weight.at<float>(j, i) = static_cast<float>(std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)));
    }
  cv::Mat sum = cv::Mat::zeros(rows, cols, CV_32F);
  for (const cv::Mat& f : features) sum += ActivateAndNormalise(f, distance_weight, o.iterations);
  cv::Mat up;
  cv::resize(sum, up, grey8.size(), 0, 0, cv::INTER_LINEAR);
  cv::normalize(up, up, 0, 1, cv::NORM_MINMAX);
  return up;
}

cv::Mat SalientMask(const cv::Mat& grey8, const SaliencyOptions& o) {
  const cv::Mat s = GraphSaliency(grey8, o);
  cv::Scalar mean, stddev;
  cv::meanStdDev(s, mean, stddev);
  return s > mean[0] + o.n_sigma * stddev[0];
}

}  // namespace rovernav::roi
