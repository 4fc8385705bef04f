#pragma once
// Rows of the ROI/landmark tables that localization reads (schema/0006_roi.sql, written by
// `rovernav roi`; the Insert functions here serve tests until then) and of the localization
// tables (schema/0010_localize.sql).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "store/records.h"
#include "store/store.h"

namespace rovernav::store {

struct OrbitalRoiView {
  std::int64_t roi_id = 0;
  TileId tile_id;
  std::string cls;                 // rock, outcrop, ground
  double class_score = 1;
  int box_x_px = 0, box_y_px = 0, box_w_px = 0, box_h_px = 0;
  int area_px = 0;
  double centroid_col_px = 0, centroid_row_px = 0;
  double centroid_e_m = 0, centroid_n_m = 0;
  double lat_deg = 0, lon_deg = 0;
  double size_m = 0;
  std::optional<double> elevation_m;
};

struct LandmarkView {
  std::int64_t landmark_id = 0;
  TraverseId traverse_id;
  std::string cls;                 // rock, outcrop
  Eigen::Vector3d p_site = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  double size_m = 0;
  int n_obs = 1;
  FrameId first_frame_id, last_frame_id;
  std::string pose_source = "vo";
};

struct RoverRoiView {
  std::int64_t rover_roi_id = 0;
  FrameId frame_id;
  std::string cls;
  double class_score = 1;
  int box_x_px = 0, box_y_px = 0, box_w_px = 0, box_h_px = 0, area_px = 0;
  std::optional<Eigen::Vector3d> p_cam;   // x/y/z_cam_m
  std::optional<Eigen::Vector3d> p_site;
  std::optional<double> size_m;
  std::optional<std::int64_t> landmark_id;
};

// The 0006 tables as localization reads them (store/roi_table.h is their writer, with its own
// records; these views and the tests' inserts are a second access path to unify). Ids of 0 are assigned by SQLite; the id is returned.
std::int64_t InsertOrbitalRoiView(Store& store, const OrbitalRoiView& roi);
std::int64_t InsertLandmarkView(Store& store, const LandmarkView& landmark);
std::int64_t InsertRoverRoiView(Store& store, const RoverRoiView& roi);
std::vector<OrbitalRoiView> ListOrbitalRoiViews(Store& store, TileId tile);
std::vector<LandmarkView> ListLandmarkViews(Store& store, TraverseId traverse);
// Rover ROIs of the traverse's landmarks that have a stereo centroid, by landmark then frame.
std::vector<RoverRoiView> ListLandmarkObservations(Store& store, TraverseId traverse);

struct LocalizationRunRecord {
  std::int64_t run_id = 0;
  TraverseId traverse_id;
  RigId rig_id;
  TileId tile_id;
  std::string decision, reason;
  std::string options_json, inputs_json, evidence_json, ceres_summary;
  std::optional<double> yaw_deg, tx_m, ty_m, tz_m;
  std::optional<Eigen::Matrix4d> alignment_covariance;
  int n_ties = 0;
  double association_s = 0, solve_s = 0;
};

struct GeoPosition {
  double lat_deg = 0, lon_deg = 0, height_m = 0, easting_m = 0, northing_m = 0;
};

struct LocalizedPoseRecord {
  FrameId frame_id;
  Rigid3d T_map_body = Rigid3d::Identity();
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  double sigma_m = 0, yaw_deg = 0, yaw_sigma_deg = 0;
  GeoPosition geo;
};

struct LandmarkPositionRecord {
  std::int64_t landmark_id = 0;
  Eigen::Vector3d p_map = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double sigma_m = 0;
  GeoPosition geo;
};

struct LocalizationTieRecord {
  std::int64_t landmark_id = 0, roi_id = 0;
  double residual_e_m = 0, residual_n_m = 0;
  std::optional<double> residual_up_m;
};

std::int64_t InsertLocalizationRun(Store& store, const LocalizationRunRecord& run);
void InsertLocalizedPose(Store& store, std::int64_t run_id, const LocalizedPoseRecord& pose);
void InsertLandmarkPosition(Store& store, std::int64_t run_id, const LandmarkPositionRecord& landmark);
void InsertLocalizationTie(Store& store, std::int64_t run_id, const LocalizationTieRecord& tie);
// The traverse's latest run (any decision), or the run with that id.
std::optional<LocalizationRunRecord> FindLocalizationRun(Store& store, TraverseId traverse,
                                                         std::optional<std::int64_t> run_id = std::nullopt);
std::vector<LocalizedPoseRecord> ListLocalizedPoses(Store& store, std::int64_t run_id);
std::vector<LandmarkPositionRecord> ListLandmarkPositions(Store& store, std::int64_t run_id);
std::vector<LocalizationTieRecord> ListLocalizationTies(Store& store, std::int64_t run_id);

}  // namespace rovernav::store
