#pragma once
// `rovernav eval roi`: stored ROIs and landmarks against the simulator's truth (truth/ folder).
//
// Matching rules (docs/accuracy.md):
// - Orbital rock recall: truth rocks (rocks.csv) of diameter >= min_rock_diameter_m whose centre
//   falls inside the tile at least 2 px from its edge; found when a ROI classified rock matches it:
//   its box, grown by 1 px on each side, holds the rock centre's pixel and its longest side is at
//   most 3 times the rock's diameter (RockMatcher, eval/sim_truth.h).
// - Orbital outcrop recall: truth outcrops (outcrops.json) whose polygon centroid is in the tile;
//   found when a ROI classified outcrop has its centroid inside the polygon (2 px tolerance).
// - Each ROI's truth class: rock when it matches a rock of the size limit by the recall's rule
//   (a ROI that counts as finding a rock is a correct rock detection: a shadow blob beside a rock
//   has mostly ground pixels), else from truth/ortho_labels.tif under its polygon: rock when >= 30 %
//   of its pixels are rock, else outcrop when >= 50 % are outcrop, else ground (a false detection).
//   The *_by_coverage figures take the label coverage alone (the earlier rule; docs/accuracy.md).
//   Precision of a class = share of the ROIs classified so whose truth class agrees;
//   ground_rejected = share of the false detections classified ground. Confusion: [truth][predicted].
// - Rocks below the size limit are a don't-care, as KITTI's DontCare regions: a ROI whose truth
//   class is ground but whose box holds the centre of a truth rock from one pixel (the tile's
//   pixel scale) up to min_rock_diameter_m is neither a correct detection nor a false one. These
//   ROIs are counted apart (small_rock_rois, by predicted class) and left out of the confusion, the
//   precisions and ground_rejected. The *_strict figures count them as false detections (the rule
//   before 2026-12-17). Rock recall is also split by diameter: [min, 1 m), [1, 2 m), >= 2 m.
// - Rover rock recall: truth rocks visible in some frame (rocks.csv visible = 1) within
//   landmark_range_m of the rover at any frame; found when a rock landmark lies within
//   max(0.5 m, diameter) of the rock's top-centre in the site frame. Rover rock precision: share of
//   rock landmarks within that distance of some truth rock.
// - landmarks.position_error_m: median distance from each rock landmark seen within
//   landmark_range_m of the rover to the nearest truth rock top-centre (matched within 1 m).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <optional>

#include "eval/recall_bins.h"
#include "store/records.h"
#include "store/roi_table.h"

namespace rovernav::eval {

struct RoiEvalOptions {
  std::string truth_dir;             // the simulator's truth/ folder
  std::int64_t tile_id = -1;         // -1: the only image tile that has ROIs
  std::string traverse;              // rover side: empty = the store's only traverse (when it has landmarks)
  double min_rock_diameter_m = 0.5;  // orbital rocks counted for recall
  double landmark_range_m = 5.0;     // rover side: landmarks/rocks this close to the rover
};

using Confusion = std::array<std::array<int, 3>, 3>;  // [truth][predicted], ground rock outcrop

struct RoiEvaluation {
  bool has_orbital = false;
  std::int64_t tile_id = 0;
  int orbital_rois = 0, truth_rocks = 0, truth_outcrops = 0, false_detections = 0;
  double orbital_rock_recall = 0, orbital_rock_precision = 0;
  double orbital_outcrop_recall = 0, orbital_outcrop_precision = 0;
  double orbital_ground_rejected = 0;
  double orbital_rock_detected = 0;  // share of the truth rocks inside some ROI's box, whatever its class
  std::array<int, 3> orbital_small_rock_rois{};  // don't-care ROIs by predicted class: ground, rock, outcrop
  double orbital_rock_precision_strict = 0;       // with the don't-care ROIs classified rock as false
  double orbital_ground_rejected_strict = 0;      // with the don't-care ROIs as false detections
  double orbital_rock_precision_by_coverage = 0;  // truth class from the label coverage alone
  double orbital_ground_rejected_by_coverage = 0;
  std::vector<RecallBin> orbital_rock_recall_by_diameter;  // bins in metres
  Confusion orbital_confusion{};
  double loo_accuracy_orbital = -1;  // -1: no model

  bool has_rover = false;
  int rover_landmarks = 0, rover_truth_rocks = 0;
  double rover_rock_recall = 0, rover_rock_precision = 0;
  double landmarks_position_error_m = -1;  // -1: no landmark matched
  int landmarks_matched = 0;
  Confusion rover_confusion{};
  double loo_accuracy_rover = -1;
};

// The stored orbital ROIs of one tile (pipeline::EvaluateRoi reads them).
struct OrbitalRoiInput {
  store::TileRecord tile;
  std::vector<store::OrbitalRoiRecord> rois;  // not empty
  double loo_accuracy = -1;                   // of the ROIs' model; -1: none
};

// The stored rover side of one traverse: its landmarks and, per frame, the truth position and ROIs.
struct RoverRoiInput {
  std::vector<store::LandmarkRecord> landmarks;
  struct Frame {
    std::string rig;
    double timestamp_s = 0;
    Eigen::Vector2d rover_xy = Eigen::Vector2d::Zero();  // truth pose, site frame
    std::vector<store::RoverRoiRecord> rois;
  };
  std::vector<Frame> frames;
  double loo_accuracy = -1;  // of the first frame's ROIs' model; -1: none
};

// InputError unless options.truth_dir is a folder.
void CheckRoiTruthFolder(const RoiEvalOptions& options);

// The rules above against options.truth_dir; a side that is absent stays has_* = false.
RoiEvaluation ScoreRoi(const std::optional<OrbitalRoiInput>& orbital, const std::optional<RoverRoiInput>& rover,
                       const RoiEvalOptions& options);

}  // namespace rovernav::eval
