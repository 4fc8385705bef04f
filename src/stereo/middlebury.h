#pragma once
// Middlebury v3 stereo scenes (Scharstein et al., GCPR 2014) as a real-data check of the space
// sweep: a rectified pair is a rig whose fronto-parallel planes are whole disparities, and
// OpenCV's StereoSGBM runs on the same pair as the peer.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "geometry/stereo_rig.h"
#include "stereo/space_sweep.h"

namespace rovernav::stereo {

// Portable float map, grey ("Pf") only; a negative scale means little-endian. Rows are stored bottom to top; the returned CV_32F has them top to bottom.
// Throws InputError naming the file when it is missing, truncated or not a grey PFM.
cv::Mat ReadPfm(const std::filesystem::path& path);
void WritePfm(const std::filesystem::path& path, const cv::Mat& image);  // little-endian grey

struct MiddleburyCalib {
  Eigen::Matrix3d K0 = Eigen::Matrix3d::Identity(), K1 = Eigen::Matrix3d::Identity();
  double doffs_px = 0;      // x offset of the principal points: cx1 - cx0
  double baseline_mm = 0;
  int width = 0, height = 0;
  int ndisp = 0;            // a bound on the disparities
};
MiddleburyCalib ParseMiddleburyCalib(const std::string& text, const std::string& file_name);

struct MiddleburyScene {
  std::string name;
  cv::Mat left, right;     // BGR im0, im1
  cv::Mat disparity_gt;    // CV_32F, +inf unknown
  cv::Mat mask_nonocc;     // CV_8U: 255 visible in both views, 128 occluded, 0 invalid
  MiddleburyCalib calib;
};
// Throws InputError naming the missing or garbled file.
MiddleburyScene LoadMiddleburyScene(const std::filesystem::path& scene_dir);

// The scene as a rig (millimetres to metres): p_right = p_left - (baseline, 0, 0).
StereoRig MiddleburyRig(const MiddleburyCalib& calib);
// Fronto-parallel planes at disparities 0 .. num_disparities - 1 (the sweep's rectified fast path).
SweepOptions MiddleburyOptions(const MiddleburyCalib& calib, int num_disparities);

struct DisparityScores {
  double bad2_pct = 0;   // % of non-occluded pixels off by more than 2 px, missing ones counted bad
  double avgerr_px = 0;  // mean absolute error over non-occluded pixels with an estimate
  double density = 0;    // fraction of non-occluded pixels with an estimate
  double time_s = 0;     // median wall time of one run, one thread
};
// disparity: CV_32F, NaN or negative where missing. Scored where mask == 255 and gt is finite.
DisparityScores ScoreDisparity(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask_nonocc);

struct MiddleburyEvaluation {
  std::string scene;
  int num_disparities = 0;
  DisparityScores ours, sgbm;
  double time_ratio = 0;  // ours / sgbm
  SweepWorkload workload;
};
// Runs the sweep and StereoSGBM (MODE_SGBM_3WAY, blockSize 5, P1 8*3*25, P2 32*3*25, uniqueness 10,
// speckle 100 / 2, disp12MaxDiff 1) with cv::setNumThreads(1) on the same disparity range.
MiddleburyEvaluation EvaluateMiddlebury(const std::filesystem::path& scene_dir, int repeats = 3);

// StereoSGBM with the parameters above, and its disparity (CV_32F, NaN where invalid).
cv::Ptr<cv::StereoSGBM> MakeSgbmPeer(int num_disparities);
cv::Mat RunSgbmPeer(cv::StereoSGBM& sgbm, const cv::Mat& left, const cv::Mat& right);
cv::Mat RunSgbmPeer(const cv::Mat& left, const cv::Mat& right, int num_disparities);  // a new matcher

}  // namespace rovernav::stereo
