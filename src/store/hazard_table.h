#pragma once
// Hazard-detection rows (schema/0009_hazard.sql): per frame the candidate obstacles and the
// occupancy grid after the frame's update (001_e93c7ad28761889e.txt section 2).
#include <optional>
#include <string>
#include <vector>

#include "store/records.h"
#include "store/store.h"

namespace rovernav::store {

struct HazardCandidateRecord {
  int box_u_px = 0, box_v_px = 0, box_width_px = 0, box_height_px = 0;  // left image
  int right_u_px = 0, right_v_px = 0;                                    // NCC match, same size
  double ncc = 0;
  double x_m = 0, y_m = 0, z_m = 0;  // site-frame centroid
  double radius_m = 0, height_m = 0, median_depth_m = 0, depth_std_m = 0;
  double c_md = 0, c_std = 0, c_v = 0, c_h = 0;
  int n_points = 0;
};

struct HazardFrameRecord {
  FrameId frame_id;
  std::string pose_source;
  std::string depth_source = "stereo";  // schema 0013: 'stereo', or 'truth' (hazard --truth-depth)
  Rigid3d T_site_body = Rigid3d::Identity();
  int sequence = 0;
  double resolution_m = 0, origin_x_m = 0, origin_y_m = 0;
  int width_cells = 0, height_cells = 0;
  double height_threshold_m = 0, occupancy_threshold = 0, fov_depth_m = 0;
  int min_obstacle_cells = 1;  // schema 0012; 1 (the paper's map) for runs stored before it
  int crop_ix = 0, crop_iy = 0, crop_cols = 0, crop_rows = 0;
  std::vector<float> log_odds;  // crop_rows x crop_cols, row 0 = crop_iy (south), NaN never observed
  int cells_in_fov = 0;
  double seconds = 0;
  std::vector<HazardCandidateRecord> candidates;
};

void InsertHazardFrame(Store& store, const HazardFrameRecord& record);  // with its candidates
std::optional<HazardFrameRecord> FindHazardFrame(Store& store, FrameId frame);
// Deletes hazard rows, candidates and 'hazard' workload counters of these frames.
void DeleteHazardFrames(Store& store, const std::vector<FrameId>& frames);

}  // namespace rovernav::store
