#pragma once
// ROI rows (schema/0006_roi.sql): trained ROI models, orbital ROIs per tile, rover ROIs per frame
// and the rover landmarks merged from them.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/records.h"
#include "store/store.h"

namespace rovernav::store {

struct RoiModelRecord {
  std::int64_t model_id = 0;
  std::string side;         // "orbital" or "rover"
  std::string name;
  std::string feature_set;  // e.g. "grey+entropy+gabor"
  int k = 1;
  double loo_accuracy = 0;
  std::string provenance;   // JSON
  std::vector<std::uint8_t> model;  // format owned by src/roi
  std::string created_at;
};

struct OrbitalRoiRecord {
  std::int64_t roi_id = 0;
  TileId tile_id;
  std::optional<std::int64_t> model_id;
  std::string roi_class;    // rock, outcrop, ground
  double class_score = 0;
  int box_x_px = 0, box_y_px = 0, box_w_px = 0, box_h_px = 0;
  std::vector<double> polygon_px;  // N x 2 (col, row)
  int area_px = 0;
  double centroid_col_px = 0, centroid_row_px = 0;
  double centroid_e_m = 0, centroid_n_m = 0;
  double lat_deg = 0, lon_deg = 0;
  double size_m = 0;
  std::optional<double> elevation_m;           // the DEM at the ground position (else at the centroid)
  // Rocks with shadow correction (schema 0011): where the rock stands, and how far that is from the centroid.
  std::optional<double> ground_lat_deg, ground_lon_deg, shadow_shift_m;
};

struct RoverRoiRecord {
  std::int64_t rover_roi_id = 0;
  FrameId frame_id;
  std::optional<std::int64_t> model_id;
  std::string roi_class;
  double class_score = 0;
  int box_x_px = 0, box_y_px = 0, box_w_px = 0, box_h_px = 0;
  int area_px = 0;
  std::optional<double> x_cam_m, y_cam_m, z_cam_m;
  std::optional<double> x_site_m, y_site_m, z_site_m;
  std::optional<double> size_m;
  std::optional<std::int64_t> landmark_id;
};

struct LandmarkRecord {
  std::int64_t landmark_id = 0;
  TraverseId traverse_id;
  std::string roi_class;    // rock or outcrop
  double x_m = 0, y_m = 0, z_m = 0;
  std::vector<double> covariance;  // 3 x 3 row-major, m^2
  double size_m = 0;
  int n_obs = 1;
  FrameId first_frame_id, last_frame_id;
  std::string pose_source;  // vo, prior or truth
};

std::int64_t InsertRoiModel(Store& store, const RoiModelRecord& record);
std::optional<RoiModelRecord> FindRoiModel(Store& store, const std::string& side, const std::string& name);
std::optional<RoiModelRecord> FindRoiModelById(Store& store, std::int64_t model_id);

std::int64_t InsertOrbitalRoi(Store& store, const OrbitalRoiRecord& record);
std::vector<OrbitalRoiRecord> ListOrbitalRois(Store& store, TileId tile);
void DeleteOrbitalRois(Store& store, TileId tile);

std::int64_t InsertRoverRoi(Store& store, const RoverRoiRecord& record);
std::vector<RoverRoiRecord> ListRoverRois(Store& store, FrameId frame);
// Rover ROIs of the traverse's landmarks that have a stereo centroid, by landmark then frame.
std::vector<RoverRoiRecord> ListLandmarkObservations(Store& store, TraverseId traverse,
                                                     std::optional<RigId> rig = std::nullopt);
std::int64_t InsertLandmark(Store& store, const LandmarkRecord& record);
// The traverse's landmarks; with `rig`, those of that rig's frames (results of rigs live side by side).
std::vector<LandmarkRecord> ListLandmarks(Store& store, TraverseId traverse, std::optional<RigId> rig = std::nullopt);
// Rover ROIs and landmarks of the traverse's frames (with `rig`, of that rig's frames only).
void DeleteRoverRois(Store& store, TraverseId traverse, std::optional<RigId> rig = std::nullopt);

}  // namespace rovernav::store
