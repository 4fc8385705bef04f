#include "store/localize_table.h"

#include "core/error.h"
#include "store/blob.h"

namespace rovernav::store {
namespace {

template <int N>
std::vector<std::uint8_t> EncodeMatrix(const Eigen::Matrix<double, N, N>& m) {
  std::vector<double> values(N * N);
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c < N; ++c) values[static_cast<std::size_t>(r * N + c)] = m(r, c);
  }
  return EncodeArray<double>(values, {N, N});
}

template <int N>
Eigen::Matrix<double, N, N> DecodeMatrix(const std::vector<std::uint8_t>& blob, const std::string& what) {
  std::vector<std::uint32_t> shape;
  const auto values = DecodeArray<double>(blob, what, &shape);
  if (shape != std::vector<std::uint32_t>{N, N}) throw StoreError(what + ": expected a " + std::to_string(N) + "x" + std::to_string(N) + " matrix");
  Eigen::Matrix<double, N, N> m;
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c < N; ++c) m(r, c) = values[static_cast<std::size_t>(r * N + c)];
  }
  return m;
}

void BindGeo(Statement& s, int first, const GeoPosition& g) {
  s.Bind(first, g.lat_deg).Bind(first + 1, g.lon_deg).Bind(first + 2, g.height_m);
  s.Bind(first + 3, g.easting_m).Bind(first + 4, g.northing_m);
}

GeoPosition ReadGeo(const Statement& s, int first) {
  return {s.Double(first), s.Double(first + 1), s.Double(first + 2), s.Double(first + 3), s.Double(first + 4)};
}

}  // namespace

std::int64_t InsertLocalizationRun(Store& store, const LocalizationRunRecord& r) {
  auto s = store.db().Cached(
      "INSERT INTO localization_runs (traverse_id, rig_id, tile_id, decision, reason, options, inputs, evidence, "
      "ceres_summary, yaw_deg, tx_m, ty_m, tz_m, alignment_covariance, n_ties, association_s, solve_s) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, r.traverse_id.value).Bind(2, r.rig_id.value).Bind(3, r.tile_id.value);
  s->Bind(4, r.decision).Bind(5, r.reason).Bind(6, r.options_json).Bind(7, r.inputs_json).Bind(8, r.evidence_json);
  s->Bind(9, r.ceres_summary).Bind(10, r.yaw_deg).Bind(11, r.tx_m).Bind(12, r.ty_m).Bind(13, r.tz_m);
  if (r.alignment_covariance) {
    s->Bind(14, EncodeMatrix<4>(*r.alignment_covariance));
  } else {
    s->BindNull(14);
  }
  s->Bind(15, r.n_ties).Bind(16, r.association_s).Bind(17, r.solve_s);
  s->Run();
  return store.db().LastInsertRowId();
}

void InsertLocalizedPose(Store& store, std::int64_t run_id, const LocalizedPoseRecord& p) {
  auto s = store.db().Cached(
      "INSERT INTO localized_poses (run_id, frame_id, x_m, y_m, z_m, qw, qx, qy, qz, position_covariance, sigma_m, "
      "yaw_deg, yaw_sigma_deg, lat_deg, lon_deg, height_m, easting_m, northing_m) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  const Eigen::Quaterniond q = RotationOf(p.T_map_body);
  const Eigen::Vector3d t = p.T_map_body.translation();
  s->Bind(1, run_id).Bind(2, p.frame_id.value).Bind(3, t.x()).Bind(4, t.y()).Bind(5, t.z());
  s->Bind(6, q.w()).Bind(7, q.x()).Bind(8, q.y()).Bind(9, q.z());
  s->Bind(10, EncodeMatrix<3>(p.position_covariance)).Bind(11, p.sigma_m).Bind(12, p.yaw_deg).Bind(13, p.yaw_sigma_deg);
  BindGeo(*s, 14, p.geo);
  s->Run();
}

void InsertLandmarkPosition(Store& store, std::int64_t run_id, const LandmarkPositionRecord& l) {
  auto s = store.db().Cached(
      "INSERT INTO landmark_positions (run_id, landmark_id, x_m, y_m, z_m, covariance, sigma_m, lat_deg, lon_deg, "
      "height_m, easting_m, northing_m) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, run_id).Bind(2, l.landmark_id).Bind(3, l.p_map.x()).Bind(4, l.p_map.y()).Bind(5, l.p_map.z());
  s->Bind(6, EncodeMatrix<3>(l.covariance)).Bind(7, l.sigma_m);
  BindGeo(*s, 8, l.geo);
  s->Run();
}

void InsertLocalizationTie(Store& store, std::int64_t run_id, const LocalizationTieRecord& t) {
  auto s = store.db().Cached(
      "INSERT INTO localization_ties (run_id, landmark_id, roi_id, residual_e_m, residual_n_m, residual_up_m) "
      "VALUES (?, ?, ?, ?, ?, ?)");
  s->Bind(1, run_id).Bind(2, t.landmark_id).Bind(3, t.roi_id).Bind(4, t.residual_e_m).Bind(5, t.residual_n_m);
  s->Bind(6, t.residual_up_m);
  s->Run();
}

std::optional<LocalizationRunRecord> FindLocalizationRun(Store& store, TraverseId traverse,
                                                         std::optional<std::int64_t> run_id) {
  auto s = store.db().Cached(
      "SELECT run_id, traverse_id, rig_id, tile_id, decision, reason, options, inputs, evidence, ceres_summary, "
      "yaw_deg, tx_m, ty_m, tz_m, alignment_covariance, n_ties, association_s, solve_s FROM localization_runs "
      "WHERE traverse_id = ? AND run_id = COALESCE(?, run_id) ORDER BY run_id DESC LIMIT 1");
  s->Bind(1, traverse.value);
  if (run_id) {
    s->Bind(2, *run_id);
  } else {
    s->BindNull(2);
  }
  if (!s->Step()) return std::nullopt;
  LocalizationRunRecord r;
  r.run_id = s->Int(0);
  r.traverse_id = TraverseId{s->Int(1)};
  r.rig_id = RigId{s->Int(2)};
  r.tile_id = TileId{s->Int(3)};
  r.decision = s->Text(4);
  r.reason = s->Text(5);
  r.options_json = s->Text(6);
  r.inputs_json = s->Text(7);
  r.evidence_json = s->Text(8);
  r.ceres_summary = s->Text(9);
  r.yaw_deg = s->OptionalDouble(10);
  r.tx_m = s->OptionalDouble(11);
  r.ty_m = s->OptionalDouble(12);
  r.tz_m = s->OptionalDouble(13);
  if (!s->IsNull(14)) r.alignment_covariance = DecodeMatrix<4>(s->Blob(14), "localization_runs.alignment_covariance");
  r.n_ties = static_cast<int>(s->Int(15));
  r.association_s = s->Double(16);
  r.solve_s = s->Double(17);
  return r;
}

std::vector<LocalizedPoseRecord> ListLocalizedPoses(Store& store, std::int64_t run_id) {
  auto s = store.db().Cached(
      "SELECT frame_id, x_m, y_m, z_m, qw, qx, qy, qz, position_covariance, sigma_m, yaw_deg, yaw_sigma_deg, "
      "lat_deg, lon_deg, height_m, easting_m, northing_m FROM localized_poses WHERE run_id = ? ORDER BY frame_id");
  s->Bind(1, run_id);
  std::vector<LocalizedPoseRecord> out;
  while (s->Step()) {
    LocalizedPoseRecord p;
    p.frame_id = FrameId{s->Int(0)};
    p.T_map_body = MakeRigid({s->Double(1), s->Double(2), s->Double(3)},
                             Eigen::Quaterniond(s->Double(4), s->Double(5), s->Double(6), s->Double(7)));
    p.position_covariance = DecodeMatrix<3>(s->Blob(8), "localized_poses.position_covariance");
    p.sigma_m = s->Double(9);
    p.yaw_deg = s->Double(10);
    p.yaw_sigma_deg = s->Double(11);
    p.geo = ReadGeo(*s, 12);
    out.push_back(p);
  }
  return out;
}

std::vector<LandmarkPositionRecord> ListLandmarkPositions(Store& store, std::int64_t run_id) {
  auto s = store.db().Cached(
      "SELECT landmark_id, x_m, y_m, z_m, covariance, sigma_m, lat_deg, lon_deg, height_m, easting_m, northing_m "
      "FROM landmark_positions WHERE run_id = ? ORDER BY landmark_id");
  s->Bind(1, run_id);
  std::vector<LandmarkPositionRecord> out;
  while (s->Step()) {
    LandmarkPositionRecord l;
    l.landmark_id = s->Int(0);
    l.p_map = {s->Double(1), s->Double(2), s->Double(3)};
    l.covariance = DecodeMatrix<3>(s->Blob(4), "landmark_positions.covariance");
    l.sigma_m = s->Double(5);
    l.geo = ReadGeo(*s, 6);
    out.push_back(l);
  }
  return out;
}

std::vector<LocalizationTieRecord> ListLocalizationTies(Store& store, std::int64_t run_id) {
  auto s = store.db().Cached(
      "SELECT landmark_id, roi_id, residual_e_m, residual_n_m, residual_up_m FROM localization_ties WHERE run_id = ? "
      "ORDER BY landmark_id");
  s->Bind(1, run_id);
  std::vector<LocalizationTieRecord> out;
  while (s->Step()) out.push_back({s->Int(0), s->Int(1), s->Double(2), s->Double(3), s->OptionalDouble(4)});
  return out;
}

namespace {

int DeleteLocalizationRunsWhere(Store& store, const std::string& where, const std::vector<std::int64_t>& ids) {
  const auto bind = [&ids](Statement& s) {
    for (std::size_t i = 0; i < ids.size(); ++i) s.Bind(static_cast<int>(i) + 1, ids[i]);
  };
  auto count = store.db().Cached("SELECT COUNT(*) FROM localization_runs WHERE " + where);
  bind(*count);
  const int runs = count->Step() ? static_cast<int>(count->Int(0)) : 0;
  if (runs == 0) return 0;
  for (const char* table : {"localized_poses", "landmark_positions", "localization_ties"}) {
    auto s = store.db().Cached(std::string("DELETE FROM ") + table +
                               " WHERE run_id IN (SELECT run_id FROM localization_runs WHERE " + where + ")");
    bind(*s);
    s->Run();
  }
  auto s = store.db().Cached("DELETE FROM localization_runs WHERE " + where);
  bind(*s);
  s->Run();
  return runs;
}

}  // namespace

int DeleteLocalizationRunsOfTraverse(Store& store, TraverseId traverse, std::optional<RigId> rig) {
  if (rig) return DeleteLocalizationRunsWhere(store, "traverse_id = ? AND rig_id = ?", {traverse.value, rig->value});
  return DeleteLocalizationRunsWhere(store, "traverse_id = ?", {traverse.value});
}

int DeleteLocalizationRunsOfTile(Store& store, TileId tile) {
  return DeleteLocalizationRunsWhere(store, "tile_id = ?", {tile.value});
}

}  // namespace rovernav::store
