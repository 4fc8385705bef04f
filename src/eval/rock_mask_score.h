#pragma once
// The scoring rules of `rovernav eval rock-masks` (pipeline/rock_mask_eval.h has the run and the
// rules in words): rover rock ROIs and their GrabCut outlines against a hand-drawn rock mask.
#include <vector>

#include <opencv2/core.hpp>

namespace rovernav::eval {

struct RockMaskScore {
  long long predicted_px = 0, truth_px = 0, intersection_px = 0, union_px = 0;
  long long outline_px = 0, outline_intersection_px = 0, outline_union_px = 0;  // the GrabCut outlines
  int rocks_outlined = 0, outlines = 0, outlines_correct = 0;
  int truth_rocks = 0, rocks_found = 0, rocks_detected = 0;
  int rock_rois = 0, rock_rois_on_rock = 0, rois = 0;
  double Iou() const { return union_px == 0 ? 0 : static_cast<double>(intersection_px) / static_cast<double>(union_px); }
  double OutlineIou() const {
    return outline_union_px == 0 ? 0 : static_cast<double>(outline_intersection_px) / static_cast<double>(outline_union_px);
  }
  double OutlinedRecall() const { return truth_rocks == 0 ? 0 : static_cast<double>(rocks_outlined) / truth_rocks; }
  double OutlinePrecision() const { return outlines == 0 ? 0 : static_cast<double>(outlines_correct) / outlines; }
  // Shares; 0 when there is nothing to share (no truth rock, no rock ROI).
  double Recall() const { return truth_rocks == 0 ? 0 : static_cast<double>(rocks_found) / truth_rocks; }
  double Detected() const { return truth_rocks == 0 ? 0 : static_cast<double>(rocks_detected) / truth_rocks; }
  double Precision() const { return rock_rois == 0 ? 0 : static_cast<double>(rock_rois_on_rock) / rock_rois; }
  void Add(const RockMaskScore& other);
};

// The rules above on one image. roi_labels: CV_32S, 0 background, i > 0 = ROI i - 1 of
// roi_is_rock; truth8: CV_8U, non-zero = rock.
RockMaskScore ScoreRockMask(const cv::Mat& roi_labels, const std::vector<bool>& roi_is_rock, const cv::Mat& truth8,
                            int min_rock_area_px);

// The outline counts of ScoreRockMask's score: outline8 (CV_8U, non-zero = outlined rock) against truth8.
void ScoreRockOutline(const cv::Mat& outline8, const cv::Mat& truth8, int min_rock_area_px, RockMaskScore* score);

// Rock pixels of a marsdata-v2 mask (yellow: red and green high, blue low), CV_8U 255.
cv::Mat RockPixelsOfMask(const cv::Mat& mask_bgr8);

}  // namespace rovernav::eval
