#include "store/roi_table.h"

#include "core/error.h"
#include "store/blob.h"

namespace rovernav::store {
namespace {

std::optional<std::int64_t> OptionalInt(Statement& s, int column) {
  if (s.IsNull(column)) return std::nullopt;
  return s.Int(column);
}

void BindOptionalInt(Statement& s, int index, const std::optional<std::int64_t>& v) {
  if (v) {
    s.Bind(index, *v);
  } else {
    s.BindNull(index);
  }
}

RoiModelRecord ReadModel(Statement& s) {
  RoiModelRecord r;
  r.model_id = s.Int(0);
  r.side = s.Text(1);
  r.name = s.Text(2);
  r.feature_set = s.Text(3);
  r.k = static_cast<int>(s.Int(4));
  r.loo_accuracy = s.Double(5);
  r.provenance = s.Text(6);
  r.model = s.Blob(7);
  r.created_at = s.Text(8);
  return r;
}

constexpr const char* kModelColumns =
    "SELECT model_id, side, name, feature_set, k, loo_accuracy, provenance, model, created_at FROM roi_models ";


constexpr const char* kRoverRoiColumns =
    "SELECT rover_roi_id, frame_id, model_id, class, class_score, box_x_px, box_y_px, box_w_px, box_h_px, area_px, "
    "x_cam_m, y_cam_m, z_cam_m, x_site_m, y_site_m, z_site_m, size_m, landmark_id FROM rover_rois ";

RoverRoiRecord ReadRoverRoi(Statement& s) {
  RoverRoiRecord r;
  r.rover_roi_id = s.Int(0);
  r.frame_id = FrameId{s.Int(1)};
  r.model_id = OptionalInt(s, 2);
  r.roi_class = s.Text(3);
  r.class_score = s.Double(4);
  r.box_x_px = static_cast<int>(s.Int(5));
  r.box_y_px = static_cast<int>(s.Int(6));
  r.box_w_px = static_cast<int>(s.Int(7));
  r.box_h_px = static_cast<int>(s.Int(8));
  r.area_px = static_cast<int>(s.Int(9));
  r.x_cam_m = s.OptionalDouble(10);
  r.y_cam_m = s.OptionalDouble(11);
  r.z_cam_m = s.OptionalDouble(12);
  r.x_site_m = s.OptionalDouble(13);
  r.y_site_m = s.OptionalDouble(14);
  r.z_site_m = s.OptionalDouble(15);
  r.size_m = s.OptionalDouble(16);
  r.landmark_id = OptionalInt(s, 17);
  return r;
}

}  // namespace

std::int64_t InsertRoiModel(Store& store, const RoiModelRecord& r) {
  auto s = store.db().Cached(
      "INSERT INTO roi_models (side, name, feature_set, k, loo_accuracy, provenance, model) VALUES (?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, r.side).Bind(2, r.name).Bind(3, r.feature_set).Bind(4, r.k).Bind(5, r.loo_accuracy);
  s->Bind(6, r.provenance).Bind(7, std::span<const std::uint8_t>(r.model)).Run();
  return store.db().LastInsertRowId();
}

std::optional<RoiModelRecord> FindRoiModel(Store& store, const std::string& side, const std::string& name) {
  auto s = store.db().Cached(std::string(kModelColumns) + "WHERE side = ? AND name = ?");
  s->Bind(1, side).Bind(2, name);
  if (!s->Step()) return std::nullopt;
  return ReadModel(*s);
}

std::optional<RoiModelRecord> FindRoiModelById(Store& store, std::int64_t model_id) {
  auto s = store.db().Cached(std::string(kModelColumns) + "WHERE model_id = ?");
  s->Bind(1, model_id);
  if (!s->Step()) return std::nullopt;
  return ReadModel(*s);
}

std::int64_t InsertOrbitalRoi(Store& store, const OrbitalRoiRecord& r) {
  auto s = store.db().Cached(
      "INSERT INTO orbital_rois (tile_id, model_id, class, class_score, box_x_px, box_y_px, box_w_px, box_h_px, "
      "polygon_px, area_px, centroid_col_px, centroid_row_px, centroid_e_m, centroid_n_m, lat_deg, lon_deg, size_m, "
      "elevation_m, ground_lat_deg, ground_lon_deg, shadow_shift_m) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, r.tile_id.value);
  BindOptionalInt(*s, 2, r.model_id);
  s->Bind(3, r.roi_class).Bind(4, r.class_score).Bind(5, r.box_x_px).Bind(6, r.box_y_px).Bind(7, r.box_w_px);
  s->Bind(8, r.box_h_px);
  s->Bind(9, EncodeArray<double>(r.polygon_px, {static_cast<std::uint32_t>(r.polygon_px.size() / 2), 2}));
  s->Bind(10, r.area_px).Bind(11, r.centroid_col_px).Bind(12, r.centroid_row_px).Bind(13, r.centroid_e_m);
  s->Bind(14, r.centroid_n_m).Bind(15, r.lat_deg).Bind(16, r.lon_deg).Bind(17, r.size_m).Bind(18, r.elevation_m);
  s->Bind(19, r.ground_lat_deg).Bind(20, r.ground_lon_deg).Bind(21, r.shadow_shift_m).Run();
  return store.db().LastInsertRowId();
}

std::vector<OrbitalRoiRecord> ListOrbitalRois(Store& store, TileId tile) {
  auto s = store.db().Cached(
      "SELECT roi_id, tile_id, model_id, class, class_score, box_x_px, box_y_px, box_w_px, box_h_px, polygon_px, "
      "area_px, centroid_col_px, centroid_row_px, centroid_e_m, centroid_n_m, lat_deg, lon_deg, size_m, elevation_m, "
      "ground_lat_deg, ground_lon_deg, shadow_shift_m FROM orbital_rois WHERE tile_id = ? ORDER BY roi_id");
  s->Bind(1, tile.value);
  std::vector<OrbitalRoiRecord> out;
  while (s->Step()) {
    OrbitalRoiRecord r;
    r.roi_id = s->Int(0);
    r.tile_id = TileId{s->Int(1)};
    r.model_id = OptionalInt(*s, 2);
    r.roi_class = s->Text(3);
    r.class_score = s->Double(4);
    r.box_x_px = static_cast<int>(s->Int(5));
    r.box_y_px = static_cast<int>(s->Int(6));
    r.box_w_px = static_cast<int>(s->Int(7));
    r.box_h_px = static_cast<int>(s->Int(8));
    r.polygon_px = DecodeArray<double>(s->Blob(9), "orbital_rois.polygon_px of roi " + std::to_string(r.roi_id));
    r.area_px = static_cast<int>(s->Int(10));
    r.centroid_col_px = s->Double(11);
    r.centroid_row_px = s->Double(12);
    r.centroid_e_m = s->Double(13);
    r.centroid_n_m = s->Double(14);
    r.lat_deg = s->Double(15);
    r.lon_deg = s->Double(16);
    r.size_m = s->Double(17);
    r.elevation_m = s->OptionalDouble(18);
    r.ground_lat_deg = s->OptionalDouble(19);
    r.ground_lon_deg = s->OptionalDouble(20);
    r.shadow_shift_m = s->OptionalDouble(21);
    out.push_back(std::move(r));
  }
  return out;
}

void DeleteOrbitalRois(Store& store, TileId tile) {
  auto s = store.db().Cached("DELETE FROM orbital_rois WHERE tile_id = ?");
  s->Bind(1, tile.value).Run();
}

std::int64_t InsertRoverRoi(Store& store, const RoverRoiRecord& r) {
  auto s = store.db().Cached(
      "INSERT INTO rover_rois (frame_id, model_id, class, class_score, box_x_px, box_y_px, box_w_px, box_h_px, area_px, "
      "x_cam_m, y_cam_m, z_cam_m, x_site_m, y_site_m, z_site_m, size_m, landmark_id) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, r.frame_id.value);
  BindOptionalInt(*s, 2, r.model_id);
  s->Bind(3, r.roi_class).Bind(4, r.class_score).Bind(5, r.box_x_px).Bind(6, r.box_y_px).Bind(7, r.box_w_px);
  s->Bind(8, r.box_h_px).Bind(9, r.area_px).Bind(10, r.x_cam_m).Bind(11, r.y_cam_m).Bind(12, r.z_cam_m);
  s->Bind(13, r.x_site_m).Bind(14, r.y_site_m).Bind(15, r.z_site_m).Bind(16, r.size_m);
  BindOptionalInt(*s, 17, r.landmark_id);
  s->Run();
  return store.db().LastInsertRowId();
}

std::vector<RoverRoiRecord> ListRoverRois(Store& store, FrameId frame) {
  auto s = store.db().Cached(std::string(kRoverRoiColumns) + "WHERE frame_id = ? ORDER BY rover_roi_id");
  s->Bind(1, frame.value);
  std::vector<RoverRoiRecord> out;
  while (s->Step()) out.push_back(ReadRoverRoi(*s));
  return out;
}

namespace {

// The traverse's frames (?1) of one rig (?2; NULL: every rig), and its landmarks of that rig: a
// landmark's rig is its first frame's (rover ROIs are per frame and frames per rig).
constexpr const char* kFramesOfRig = "(SELECT frame_id FROM frames WHERE traverse_id = ?1 AND rig_id = COALESCE(?2, rig_id))";
const std::string kLandmarksOfRig =
    std::string("(SELECT landmark_id FROM landmarks WHERE traverse_id = ?1 AND first_frame_id IN ") + kFramesOfRig + ")";

void BindTraverseAndRig(Statement& s, TraverseId traverse, std::optional<RigId> rig) {
  s.Bind(1, traverse.value);
  if (rig) s.Bind(2, rig->value);
  else s.BindNull(2);
}

}  // namespace

std::vector<RoverRoiRecord> ListLandmarkObservations(Store& store, TraverseId traverse, std::optional<RigId> rig) {
  auto s = store.db().Cached(std::string(kRoverRoiColumns) +
                             "WHERE x_cam_m IS NOT NULL AND y_cam_m IS NOT NULL AND z_cam_m IS NOT NULL AND landmark_id IN " +
                             kLandmarksOfRig + " ORDER BY landmark_id, frame_id");
  BindTraverseAndRig(*s, traverse, rig);
  std::vector<RoverRoiRecord> out;
  while (s->Step()) out.push_back(ReadRoverRoi(*s));
  return out;
}

std::int64_t InsertLandmark(Store& store, const LandmarkRecord& r) {
  if (r.covariance.size() != 9) throw StoreError("landmark covariance must have 9 values");
  auto s = store.db().Cached(
      "INSERT INTO landmarks (traverse_id, class, x_m, y_m, z_m, covariance, size_m, n_obs, first_frame_id, "
      "last_frame_id, pose_source) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, r.traverse_id.value).Bind(2, r.roi_class).Bind(3, r.x_m).Bind(4, r.y_m).Bind(5, r.z_m);
  s->Bind(6, EncodeArray<double>(r.covariance, {3, 3})).Bind(7, r.size_m).Bind(8, r.n_obs);
  s->Bind(9, r.first_frame_id.value).Bind(10, r.last_frame_id.value).Bind(11, r.pose_source).Run();
  return store.db().LastInsertRowId();
}

std::vector<LandmarkRecord> ListLandmarks(Store& store, TraverseId traverse, std::optional<RigId> rig) {
  auto s = store.db().Cached(
      std::string("SELECT landmark_id, traverse_id, class, x_m, y_m, z_m, covariance, size_m, n_obs, first_frame_id, "
                  "last_frame_id, pose_source FROM landmarks WHERE landmark_id IN ") +
      kLandmarksOfRig + " ORDER BY landmark_id");
  BindTraverseAndRig(*s, traverse, rig);
  std::vector<LandmarkRecord> out;
  while (s->Step()) {
    LandmarkRecord r;
    r.landmark_id = s->Int(0);
    r.traverse_id = TraverseId{s->Int(1)};
    r.roi_class = s->Text(2);
    r.x_m = s->Double(3);
    r.y_m = s->Double(4);
    r.z_m = s->Double(5);
    std::vector<std::uint32_t> shape;
    r.covariance = DecodeArray<double>(s->Blob(6), "landmarks.covariance of " + std::to_string(r.landmark_id), &shape);
    if (shape != std::vector<std::uint32_t>{3, 3}) throw StoreError("landmarks.covariance: shape is not 3x3");
    r.size_m = s->Double(7);
    r.n_obs = static_cast<int>(s->Int(8));
    r.first_frame_id = FrameId{s->Int(9)};
    r.last_frame_id = FrameId{s->Int(10)};
    r.pose_source = s->Text(11);
    out.push_back(std::move(r));
  }
  return out;
}

void DeleteRoverRois(Store& store, TraverseId traverse, std::optional<RigId> rig) {
  // ROIs before the landmarks they reference; a landmark's rig is its first frame's, not its ROIs'.
  for (const std::string& sql :
       {std::string("DELETE FROM rover_rois WHERE frame_id IN ") + kFramesOfRig,
        "DELETE FROM landmarks WHERE landmark_id IN " + kLandmarksOfRig,
        std::string("DELETE FROM workload_counters WHERE stage = 'roi' AND frame_id IN ") + kFramesOfRig}) {
    auto s = store.db().Cached(sql);
    BindTraverseAndRig(*s, traverse, rig);
    s->Run();
  }
}

}  // namespace rovernav::store
