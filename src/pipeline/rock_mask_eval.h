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

#include "eval/rock_mask_score.h"
#include "roi/rock_outline.h"
#include "roi/rover_detector.h"
#include "store/store.h"

namespace rovernav::pipeline {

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
  eval::RockMaskScore score;
};

struct RockMaskEvaluation {
  std::string model_name, feature_set;  // leave-one-image-out: "leave-one-image-out" and the 4.2 set
  int k = 0;
  int training_samples = 0;  // stored model: its samples; leave-one-image-out: the mean per image
  std::vector<RockMaskImageResult> images;
  eval::RockMaskScore total;  // pixels and counts pooled over the images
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
