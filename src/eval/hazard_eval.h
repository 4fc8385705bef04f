#pragma once
// `rovernav eval hazard`: the stored obstacle map against the simulator's rocks (truth/rocks.csv),
// object-wise, as 001_e93c7ad28761889e.txt section 3 scores it (F-beta, beta = 1.5). The matching
// rule is documented in docs/cli.md ("eval hazard"). pipeline::EvaluateHazard reads the stored run
// into a HazardRun and the truth rocks, and calls ScoreHazard.
#include <string>
#include <vector>

#include "eval/recall_bins.h"
#include "eval/sim_truth.h"
#include "geometry/stereo_rig.h"
#include "hazard/occupancy_grid.h"
#include "store/hazard_table.h"

namespace rovernav::eval {

struct HazardEvalOptions {
  std::string traverse;
  std::string rig;  // empty: the traverse's primary rig
  std::string truth_dir;           // the simulator's truth/ folder (rocks.csv)
  double height_threshold_m = -1;  // truth rocks taller than this count; < 0: the run's threshold
  double match_tolerance_m = 0.3;  // a detection within rock radius + this of a rock's centre hits it
  double near_range_m = 5;         // missed_within_5m: rocks that came this close inside the FOV
  double beta = 1.5;               // the paper's F-beta
  // 001 section 3.1's object-wise score: obstacles are rocks at least threshold + dont_care_m
  // tall inside the propagated field of view within obstacle_range_m; rocks in
  // [threshold, threshold + dont_care_m) count neither way.
  double dont_care_m = 0.05;
  double obstacle_range_m = 10;
};

// One scoring rule's object counts and its F-beta. tp: obstacles (truth rocks) detected; fp:
// detected objects that are false positives; fn: obstacles not detected; dont_care: rocks in
// the don't-care band inside the field of view (0 under the strict rule).
struct HazardObjectScore {
  int tp = 0, fp = 0, fn = 0, dont_care = 0;
  double precision = 0, recall = 0, f_beta = 0;
  int missed_within_5m = 0;        // obstacles never detected that came within near_range_m in the FOV
};

struct HazardEvaluation {
  // f1_5: obstacles at least threshold + dont_care_m tall, don't-cares below that (001 section 3.1).
  HazardObjectScore object;
  // f1_5_strict: every rock taller than the threshold is an obstacle, every detected object that
  // hits none is a false positive; precision over detected objects. The fields below are its detail.
  HazardObjectScore strict;
  double dont_care_m = 0;          // as used
  int frames = 0;
  std::string depth_source;        // of the stored run: 'stereo', or 'truth' for a hazard --truth-depth run
  int truth_rocks = 0;             // taller than the threshold, centre inside the propagated FOV
  int detected_rocks = 0;          // of which hit by at least one obstacle
  int obstacles = 0;               // connected components (8-neighbour) of the final obstacle map
  int correct_obstacles = 0;       // components hitting a rock taller than the threshold
  int false_positives = 0;         // obstacles - correct_obstacles
  int false_positives_on_small_rocks = 0;  // of which hit a rock below the threshold
  double precision = 0, recall = 0, f_beta = 0;  // f_beta is f1_5 for beta = 1.5
  int missed_within_5m = 0;
  std::vector<RecallBin> recall_by_height;  // truth rocks by height (m): [H, H + 5 cm), [H + 5 cm, H + 15 cm), above
  double range_m = 0;              // furthest correct per-frame detection from its camera
  double height_error_m = 0;       // median |height - truth height| of per-frame detections on truth rocks
  int height_samples = 0;
  double height_threshold_m = 0;   // as used
  struct Miss {
    long long rock_id = 0;
    double x_m = 0, y_m = 0, height_m = 0, closest_m = 0;
  };
  std::vector<Miss> misses;        // truth rocks not detected, with their closest in-FOV range
  struct FalsePositive {
    double x_m = 0, y_m = 0;       // centroid of the obstacle's cells, site frame
    int cells = 0;
    double nearest_rock_m = 0;     // edge distance to the nearest truth rock (centre distance - radius; inf: none)
    double nearest_rock_height_m = 0;
  };
  std::vector<FalsePositive> false_positive_obstacles;  // obstacles that hit no rock above the threshold
};

// A stored hazard run as the scoring needs it (the store's record types, no store access).
struct HazardRun {
  StereoRig rig;
  std::vector<Rigid3d> T_site_body;                     // pose used per frame
  std::vector<store::HazardFrameRecord> frames;         // per frame, in the same order
  hazard::GridOptions grid;                             // geometry and thresholds the run used
  std::string depth_source;
  const hazard::OccupancyGrid* final_grid = nullptr;    // every frame's cells replayed in order
};

// InputError unless beta > 0, the match tolerance >= 0, the near range > 0, the don't-care margin
// >= 0 and the obstacle range > 0.
void CheckHazardEvalOptions(const HazardEvalOptions& options);

// rocks: truth/rocks.csv read with kHazardRockColumns.
HazardEvaluation ScoreHazard(const HazardRun& run, const std::vector<TruthRock>& rocks,
                             const HazardEvalOptions& options);

}  // namespace rovernav::eval
