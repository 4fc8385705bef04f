#pragma once
// `rovernav map`: space-sweep dense stereo (000_a9c6031ef00979ae.txt section 3.1) over stored
// frames of one rig: depth, confidence, points in the rover and site frames, and an elevation map.
#include <optional>
#include <string>
#include <vector>

#include "pipeline/pose_source.h"
#include "pipeline/sol_range.h"
#include "store/store.h"

namespace rovernav::pipeline {

struct MapRunOptions {
  std::string traverse;          // empty: the store's only traverse
  std::string rig;  // empty: the traverse's primary rig
  std::vector<int> frame_indices;  // positions in the rig's frame list; empty = all
  std::optional<SolRange> sol;     // only the frames (of those) on these sols
  bool restart = false;
  bool ground_parallel = true;   // ground-parallel planes from the rover's attitude (the paper's gain)
  bool fit_ground = true;        // ground-parallel planes fitted to the terrain in view (stereo/ground_fit.h)
  int num_planes = 160;            // ground planes span the height range: ~1 cm steps
  int pyramid_level = 0;
  // Aggregation window; 0: 17 px per 1024 px of image width at the sweep's level (odd, 5..31),
  // the 1024 px NavCam's choice (docs/experiments.md), a narrower camera's pixel seeing more ground.
  int window_px = 0;
  bool zncc = true;              // false: SAD
  bool aggregate = true;         // semi-global aggregation over the sweep volume
  // Accuracy post-passes (stereo::SweepOptions): sub-plane refinement on the raw ZNCC, its
  // optimum-at-edge and score tests, left-right tolerance, speckle removal. Defaults chosen on the
  // simulated rocky/flat NavCam frames (docs/accuracy.md, "Mapping").
  double refine_step_px = 0.5;
  int refine_window_px = 5;      // the refinement's own window (0: window_px)
  bool refine_reject_at_edge = true;
  double min_refined_zncc = -1.0;
  double left_right_max_planes = 2.0;
  double occlusion_max_planes = 1.0;  // z-buffer test tolerance (stereo::SweepOptions)
  int speckle_max_px = 100;
  double speckle_max_diff_planes = 1.0;
  int fill_max_px = 64;          // hole filling (stereo::SweepOptions): 0 off
  int fill_min_directions = 6;
  double fill_max_spread_planes = 4.0;
  double uniqueness_ratio = 0.05;  // best aggregated cost must beat non-neighbouring planes by this fraction
  double budget_s = 0;           // > 0: pick pyramid level and planes to fit (anytime)
  double min_height_m = -0.3;    // ground-parallel sweep range around the ground plane
  double max_height_m = 0.8;
  double max_range_m = 4.0;      // mapped region: ~4 m ahead (section 2)
  double cell_size_m = 0.03;     // elevation map cells (2-5 cm)
  int point_stride = 2;          // stored points: every n-th pixel
  PoseSource pose_source = PoseSource::kAuto;  // VO (same timestamp, any rig), else prior, else truth
  bool show_progress = true;
};

struct MapRunSummary {
  int frames_total = 0;          // frames selected
  int frames_processed = 0;
  int frames_already_done = 0;
  double seconds = 0;
  double mean_valid_fraction = 0;
};

MapRunSummary RunMapping(store::Store& store, const MapRunOptions& options);

}  // namespace rovernav::pipeline
