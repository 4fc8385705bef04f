#pragma once
// Rows of the localization tables (schema/0010_localize.sql). The ROI and landmark rows that
// localization reads are store/roi_table.h's.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "store/records.h"
#include "store/store.h"

namespace rovernav::store {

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
// Deletes the localization runs of a traverse (or of a tile) with their poses, landmark positions
// and ties: they reference the landmarks (orbital ROIs) that `rovernav roi --restart` replaces.
// Returns how many runs were deleted. Call inside the caller's transaction.
// With `rig`, only the runs on that rig's landmarks and keyframes.
int DeleteLocalizationRunsOfTraverse(Store& store, TraverseId traverse, std::optional<RigId> rig = std::nullopt);
int DeleteLocalizationRunsOfTile(Store& store, TileId tile);

}  // namespace rovernav::store
