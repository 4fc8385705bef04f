#pragma once
// `rovernav hazard`: the stereo obstacle detector and Bayesian occupancy grid of
// 001_e93c7ad28761889e.txt section 2 over a traverse's stored frames of one rig. Stores per frame
// the candidate obstacles, the grid cells the frame updated, the pose used and workload counters.
#include <string>
#include <vector>

#include "hazard/obstacle_detector.h"
#include "hazard/occupancy_grid.h"
#include "pipeline/pose_source.h"
#include "store/store.h"

namespace rovernav::pipeline {

struct HazardRunOptions {
  std::string traverse;              // empty: the store's only traverse
  std::string rig;                   // empty: the traverse's primary rig
  std::vector<int> frame_indices;    // positions in the rig's frame list, increasing; empty = all
  bool restart = false;              // drop stored hazard rows of these frames and recompute
  PoseSource pose_source = PoseSource::kAuto;  // VO, else prior, else truth
  hazard::DetectorOptions detector;  // section 2.1-2.2
  hazard::GridOptions grid;          // section 2.3; origin and size are set from the traverse
  double grid_margin_m = 5;          // grid: frames' positions + fov_depth_m + this, all sides
  // Diagnostics: the simulator's truth/ folder, whose depth maps then replace block matching, to
  // measure the detector's ceiling without stereo noise (dense path, rectified rig). Empty: stereo.
  std::string truth_depth_dir;
  bool show_progress = true;

  std::string Validate() const;      // empty when valid
};

// hazard_frames.depth_source (schema 0013): block matching, or the simulator's depth maps.
inline constexpr const char* kDepthFromStereo = "stereo";
inline constexpr const char* kDepthFromTruth = "truth";
// How exports and reports name a run's depth source: for anything but stereo, that it is a
// diagnostic (hazard --truth-depth), not an operational result.
std::string DescribeDepthSource(const std::string& depth_source);

struct HazardRunSummary {
  int frames_total = 0;              // frames selected
  int frames_processed = 0;
  int frames_already_done = 0;
  int candidates = 0;                // stored candidates of the processed frames
  int obstacle_cells = 0;            // cells of the obstacle map after the run
  double seconds = 0;
  double mean_frame_seconds = 0;     // detection + grid update per processed frame
  std::string depth_source;          // kDepthFromStereo or kDepthFromTruth
};

HazardRunSummary RunHazardDetection(store::Store& store, const HazardRunOptions& options);

// The stored hazard frames of a traverse's rig, in the run's order (sequence).
struct StoredHazardRun {
  std::vector<store::FrameId> frames;
  std::vector<Rigid3d> T_site_body;          // pose used per frame
  hazard::GridOptions grid;                  // geometry and thresholds the run used
  std::string depth_source;                  // 'stereo', 'truth' (hazard --truth-depth) or 'mixed'
};
StoredHazardRun ListHazardRun(store::Store& store, const store::TraverseRecord& traverse, const store::RigRecord& rig);

// The final occupancy grid of the stored run (every frame's cells replayed in order). InputError
// naming the store when the rig has no hazard frames ("run rovernav hazard first").
hazard::OccupancyGrid LoadFinalGrid(store::Store& store, const store::TraverseRecord& traverse,
                                    const store::RigRecord& rig);

}  // namespace rovernav::pipeline
