#pragma once
// `rovernav eval rock-masks`: rover-side rock detection (002_cc4ba08b552528cf.txt 4.1-4.2) on real
// single images with hand-drawn rock masks (../shared/data/mars-rocks/marsdata-v2: img_N.png and
// mask_N.png, rock = yellow), classified by a rover ROI model stored in the store.
//
// Matching rules (docs/accuracy.md):
// - Predicted rock pixels: the pixels of the blobs the model classifies rock. Pixel IoU =
//   |predicted AND mask| / |predicted OR mask|.
// - Truth rocks: the mask's 8-connected components of at least min_rock_area_px. A rock is found
//   when some rock ROI has at least half of its pixels inside that rock (fragments of one rock
//   count once); `detected` is the same with ROIs of any class (the detector's own recall).
// - ROI precision: share of the rock ROIs with at least half of their pixels on some mask rock.
// - Outline IoU (not in the paper): the pixel IoU of the rock outlines that roi::OutlineRocks grows
//   from the rock ROIs (GrabCut), against the same mask. A truth rock is outlined when one
//   8-connected outline component has an IoU of at least 0.5 with it (the usual instance rule);
//   each outline component of min_rock_area_px or more is correct when it outlines some rock so.
//
// The model is either a stored rover model (trained on the simulator: the domain transfer) or,
// with leave_one_image_out, trained for each image on the blobs of the other images, labelled by
// their masks as the simulator's labels label blobs (rock when >= 30 % of the blob is rock), with
// the rover's 4.2 classifier ({grey, Gabor, entropy}, PCA, k = 5).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "roi/rock_outline.h"
#include "roi/rover_detector.h"
#include "store/store.h"

namespace rovernav::pipeline {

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

struct RockMaskEvalOptions {
  std::string images_dir;           // img_N.png next to mask_N.png
  std::string model = "default";    // rover ROI model in the store
  bool leave_one_image_out = false; // train on the other images instead (no store needed)
  std::string overlay_dir;          // non-empty: <dir>/rocks_N.png (rock ROIs red, mask outline yellow)
  int min_rock_area_px = 50;        // smaller mask components are not counted as rocks
  roi::RoverDetectorOptions detector;  // the stereo fields are unused
  roi::RockOutlineOptions outline;     // the outlines grown from the rock ROIs
};

struct RockMaskImageResult {
  std::string name;  // N of img_N.png
  int width = 0, height = 0;
  RockMaskScore score;
};

struct RockMaskEvaluation {
  std::string model_name, feature_set;  // leave-one-image-out: "leave-one-image-out" and the 4.2 set
  int k = 0;
  int training_samples = 0;  // stored model: its samples; leave-one-image-out: the mean per image
  std::vector<RockMaskImageResult> images;
  RockMaskScore total;  // pixels and counts pooled over the images
  double mean_iou = 0;  // mean of the per-image IoUs
  double mean_outline_iou = 0;
  double seconds = 0;
};

// InputError naming the folder or file: no such folder, no image pair, an unreadable image, a mask
// whose size differs from its image's, no such model in the store, or (leave-one-image-out) fewer
// than two images or other images without both rock and ground blobs. store may be null with
// leave_one_image_out.
RockMaskEvaluation EvaluateRockMasks(store::Store* store, const RockMaskEvalOptions& options);

}  // namespace rovernav::pipeline
