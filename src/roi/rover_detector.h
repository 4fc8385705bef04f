#pragma once
// Rover-side ROI detection of 002_cc4ba08b552528cf.txt 4.1: the blob chain of 3.1 with larger
// Hessian sigmas and entropy neighbourhood (4.1.1), OR-ed with graph-based saliency (4.1.2), kept
// where stereo says the pixel stands above the ground line of the V-disparity (4.1.3).
#include <opencv2/core.hpp>
#include <string>

#include "roi/blob_detector.h"
#include "roi/saliency.h"

namespace rovernav::roi {

struct RoverDetectorOptions {
  BlobDetectorOptions blobs = [] {
    BlobDetectorOptions b;
    b.hessian_sigmas_px = {2.0, 4.0, 8.0};  // 4.1.1: larger scales than the orbital ones
    b.entropy_window_px = 15;               // 4.1.1: larger neighbourhood
    b.min_blob_area_px = 12;
    return b;
  }();
  SaliencyOptions saliency;
  bool use_saliency = true;
  // 4.1.3: OpenCV StereoSGBM disparity and the V-disparity ground line.
  int num_disparities = 64;       // multiple of 16
  int sgbm_block_px = 5;
  double ground_margin_px = 1.0;  // above the line: disparity larger than the ground's by this
  int ransac_iterations = 200;
  std::uint64_t seed = 1;

  std::string Validate() const;
};

struct GroundLine {
  double slope = 0, intercept = 0;  // ground disparity d = slope * row + intercept
  int rows_used = 0;
  bool valid = false;
};

struct RoverDetection {
  BlobDetection blobs;
  cv::Mat disparity;     // CV_32F, NaN where unknown
  cv::Mat above_ground;  // CV_8U 255 where the disparity is above the ground line
  cv::Mat salient;       // CV_8U saliency candidates (empty when off)
  GroundLine ground;
};

// Rectified 8-bit pair -> disparity in pixels (CV_32F, NaN invalid), by cv::StereoSGBM.
cv::Mat SgbmDisparity(const cv::Mat& left8, const cv::Mat& right8, int num_disparities, int block_px);
// 4.1.3: the V-disparity (per-row histogram of disparity) and its ground line, fitted by seeded
// RANSAC through each row's most frequent disparity.
GroundLine FitGroundLine(const cv::Mat& disparity, int num_disparities, int iterations, std::uint64_t seed);
cv::Mat AboveGround(const cv::Mat& disparity, const GroundLine& line, double margin_px);

RoverDetection DetectRoverRois(const cv::Mat& left8, const cv::Mat& right8, const RoverDetectorOptions& options);
// One image, no stereo (a single Mastcam frame): 4.1.1 OR 4.1.2 without the 4.1.3 gate, so every
// blob stands; disparity, above_ground and ground stay empty. Grey or BGR input.
RoverDetection DetectRoverRoisMono(const cv::Mat& image8, const RoverDetectorOptions& options);

}  // namespace rovernav::roi
