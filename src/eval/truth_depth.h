#pragma once
// The simulator's ground-truth depth maps (truth/truth.json, truth/depth/<rig>/NNNNNN.tif: float32
// z along the left camera's optical axis, 0 where there is no terrain), found by frame timestamp.
// Used by `eval map` and by `hazard --truth-depth` (the detector's ceiling without stereo noise).
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <string>

#include "geometry/stereo_rig.h"

namespace rovernav::eval {

class TruthDepthMaps {
 public:
  // Reads truth_dir/truth.json; throws InputError when it is missing or not valid JSON.
  TruthDepthMaps(const std::filesystem::path& truth_dir, const std::string& rig);

  // The map's path for the frame at timestamp_s; throws InputError naming truth.json when the rig
  // has none there.
  std::filesystem::path PathAt(double timestamp_s) const;
  // The CV_32F map; throws InputError naming the file when it is missing or not float32.
  cv::Mat LoadAt(double timestamp_s) const;
  // The right camera's map (truth.json's depth_right, written since issue 29): empty when the
  // truth has none for this frame (older scenes); throws as LoadAt when the file is bad.
  cv::Mat LoadRightAt(double timestamp_s) const;

 private:
  std::filesystem::path truth_dir_, index_path_;
  std::string rig_;
  std::map<double, std::string> depth_by_time_, depth_right_by_time_;
};

// Which left pixels of a pinhole rig's truth the right camera sees too: the truth point of each
// left pixel, projected into the right camera, lands inside it on a right truth depth within 2 %
// of its own (not hidden by a nearer surface). CV_8U, 1 visible, 0 not or no terrain; the size of
// truth_left_m. Throws InputError when the maps are not of the rig's sizes.
cv::Mat VisibleInBothViews(const StereoRig& rig, const cv::Mat& truth_left_m, const cv::Mat& truth_right_m);

// A CAHV-family rig's truth (per original left pixel, the coordinate along the model's A; the
// same z for the pinhole models the simulator renders through) on the rectified left camera's
// pixels, z along its axis: the grid the stages' depth maps are made on. Each rectified pixel takes
// the truth where its remapped ray meets the original image, bilinear where the four neighbours
// agree within 2 % (nearest across an edge); 0 where the original does not see. A pinhole rig's
// truth is returned as it is. Built once per rig: the remap and the rays are the expensive part.
class RectifiedTruthDepth {
 public:
  explicit RectifiedTruthDepth(const StereoRig& rig);
  // Throws InputError when the truth is not of the left model's size.
  cv::Mat Of(const cv::Mat& truth_depth_m) const;

 private:
  std::string rig_name_;
  int original_width_ = 0, original_height_ = 0;
  cv::Mat map_x_, map_y_;  // CV_32F, the rectified left's remap into the original (empty: pinhole)
  // Per rectified pixel, the depth along its axis of the point its original ray reaches at a
  // distance d along A: z = offset_m + scale * d (0, 0 where the original does not see it).
  cv::Mat offset_m_, scale_;  // CV_64F
};

}  // namespace rovernav::eval
