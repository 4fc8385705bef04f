#include "roi/rover_detector.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace rovernav::roi {

std::string RoverDetectorOptions::Validate() const {
  if (const std::string p = blobs.Validate(); !p.empty()) return p;
  if (const std::string p = saliency.Validate(); !p.empty()) return p;
  if (num_disparities < 16 || num_disparities % 16 != 0) return "num_disparities must be a positive multiple of 16";
  if (sgbm_block_px < 1 || sgbm_block_px % 2 == 0) return "sgbm_block_px must be odd";
  if (!(ground_margin_px >= 0)) return "ground_margin_px must be >= 0";
  if (ransac_iterations < 1) return "ransac_iterations must be >= 1";
  return "";
}

cv::Mat SgbmDisparity(const cv::Mat& left8, const cv::Mat& right8, int num_disparities, int block_px) {
  const cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, num_disparities, block_px, 8 * block_px * block_px,
                                                              32 * block_px * block_px, 1, 0, 10, 100, 2,
                                                              cv::StereoSGBM::MODE_SGBM);
  cv::Mat raw;
  sgbm->compute(left8, right8, raw);  // CV_16S, 4 fractional bits
  cv::Mat d(raw.size(), CV_32F);
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const short v = raw.at<short>(y, x);
      d.at<float>(y, x) = v > 0 ? v / 16.0f : std::nanf("");
    }
  return d;
}

GroundLine FitGroundLine(const cv::Mat& disparity, int num_disparities, int iterations, std::uint64_t seed) {
  // V-disparity: each row's histogram; the ground is the row's mode (mostly-ground scenes).
  std::vector<cv::Point2d> modes;  // (row, disparity)
  std::vector<int> hist(static_cast<std::size_t>(num_disparities));
  for (int y = 0; y < disparity.rows; ++y) {
    std::fill(hist.begin(), hist.end(), 0);
    int valid = 0;
    for (int x = 0; x < disparity.cols; ++x) {
      const float d = disparity.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      ++hist[static_cast<std::size_t>(std::clamp(static_cast<int>(d), 0, num_disparities - 1))];
      ++valid;
    }
    if (valid < disparity.cols / 4) continue;
    const int mode = static_cast<int>(std::max_element(hist.begin(), hist.end()) - hist.begin());
    if (mode > 0) modes.emplace_back(y, mode + 0.5);
  }
  GroundLine best;
  if (modes.size() < 2) return best;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, modes.size() - 1);
  int best_inliers = -1;
  for (int it = 0; it < iterations; ++it) {
    const cv::Point2d a = modes[pick(rng)], b = modes[pick(rng)];
    if (std::abs(a.x - b.x) < 2) continue;
    const double slope = (b.y - a.y) / (b.x - a.x), intercept = a.y - slope * a.x;
    if (slope <= 0) continue;  // the ground's disparity grows towards the bottom rows
    int inliers = 0;
    for (const cv::Point2d& m : modes) inliers += std::abs(m.y - (slope * m.x + intercept)) < 1.5;
    if (inliers > best_inliers) {
      best_inliers = inliers;
      best.slope = slope;
      best.intercept = intercept;
    }
  }
  if (best_inliers < 2) return best;
  // Least squares over the inliers.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const cv::Point2d& m : modes) {
    if (std::abs(m.y - (best.slope * m.x + best.intercept)) >= 1.5) continue;
    sx += m.x;
    sy += m.y;
    sxx += m.x * m.x;
    sxy += m.x * m.y;
    ++n;
  }
  const double den = n * sxx - sx * sx;
  if (n >= 2 && std::abs(den) > 1e-9) {
    best.slope = (n * sxy - sx * sy) / den;
    best.intercept = (sy - best.slope * sx) / n;
  }
  best.rows_used = n;
  best.valid = true;
  return best;
}

cv::Mat AboveGround(const cv::Mat& disparity, const GroundLine& line, double margin_px) {
  cv::Mat mask = cv::Mat::zeros(disparity.size(), CV_8U);
  if (!line.valid) return mask;
  for (int y = 0; y < disparity.rows; ++y) {
    const double ground = line.slope * y + line.intercept;
    for (int x = 0; x < disparity.cols; ++x) {
      const float d = disparity.at<float>(y, x);
      if (std::isfinite(d) && d > ground + margin_px) mask.at<std::uint8_t>(y, x) = 255;
    }
  }
  return mask;
}

RoverDetection DetectRoverRois(const cv::Mat& left8, const cv::Mat& right8, const RoverDetectorOptions& o) {
  RoverDetection r;
  r.disparity = SgbmDisparity(left8, right8, o.num_disparities, o.sgbm_block_px);
  r.ground = FitGroundLine(r.disparity, o.num_disparities, o.ransac_iterations, o.seed);
  r.above_ground = AboveGround(r.disparity, r.ground, o.ground_margin_px);
  // A little closing so that one rock's above-ground pixels form one gate.
  cv::morphologyEx(r.above_ground, r.above_ground, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  if (o.use_saliency) r.salient = SalientMask(left8, o.saliency);
  r.blobs = DetectBlobs(left8, o.blobs, r.salient, r.above_ground);
  return r;
}

RoverDetection DetectRoverRoisMono(const cv::Mat& image8, const RoverDetectorOptions& o) {
  cv::Mat grey8 = image8;
  if (image8.channels() == 3) cv::cvtColor(image8, grey8, cv::COLOR_BGR2GRAY);
  RoverDetection r;
  if (o.use_saliency) r.salient = SalientMask(grey8, o.saliency);
  r.blobs = DetectBlobs(grey8, o.blobs, r.salient, cv::Mat());
  return r;
}

}  // namespace rovernav::roi
