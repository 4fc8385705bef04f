#include "store/store.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "geometry/crs.h"
#include "store/blob.h"
#include "store/migrations.h"

namespace rovernav::store {
namespace {

std::vector<std::uint8_t> EncodePose(const Rigid3d& T) {
  const Eigen::Quaterniond q = RotationOf(T);
  const double values[7] = {T.translation().x(), T.translation().y(), T.translation().z(),
                            q.w(), q.x(), q.y(), q.z()};
  return EncodeArray<double>(values, {7});
}

Rigid3d DecodePose(const std::vector<std::uint8_t>& blob, const std::string& what) {
  std::vector<std::uint32_t> shape;
  const auto v = DecodeArray<double>(blob, what, &shape);
  if (shape != std::vector<std::uint32_t>{7}) throw StoreError(what + ": pose blob must hold 7 values");
  return MakeRigid({v[0], v[1], v[2]}, Eigen::Quaterniond(v[3], v[4], v[5], v[6]));
}

std::vector<std::uint8_t> EncodeDistortion(const std::array<double, 5>& d) {
  return EncodeArray<double>(d, {5});
}

std::array<double, 5> DecodeDistortion(const std::vector<std::uint8_t>& blob, const std::string& what) {
  const auto v = DecodeArray<double>(blob, what);
  if (v.size() != 5) throw StoreError(what + ": distortion blob must hold 5 values");
  return {v[0], v[1], v[2], v[3], v[4]};
}

// Binds 7 pose columns starting at `first` (NULLs when absent).
void BindOptionalPose(Statement& statement, int first, const std::optional<Rigid3d>& T) {
  if (!T) {
    for (int i = 0; i < 7; ++i) statement.BindNull(first + i);
    return;
  }
  const Eigen::Quaterniond q = RotationOf(*T);
  const double values[7] = {T->translation().x(), T->translation().y(), T->translation().z(),
                            q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 7; ++i) statement.Bind(first + i, values[i]);
}

std::optional<Rigid3d> ReadOptionalPose(const Statement& statement, int first) {
  if (statement.IsNull(first)) return std::nullopt;
  double v[7];
  for (int i = 0; i < 7; ++i) v[i] = statement.Double(first + i);
  return MakeRigid({v[0], v[1], v[2]}, Eigen::Quaterniond(v[3], v[4], v[5], v[6]));
}

constexpr const char* kSiteColumns =
    "site_id, name, body, a_m, inv_f, origin_lat_deg, origin_lon_deg, origin_height_m";

SiteRecord ReadSite(const Statement& s) {
  SiteRecord site;
  site.id = SiteId{s.Int(0)};
  site.name = s.Text(1);
  site.body = s.Text(2);
  site.a_m = s.Double(3);
  site.inv_f = s.Double(4);
  site.origin_lat_deg = s.Double(5);
  site.origin_lon_deg = s.Double(6);
  site.origin_height_m = s.Double(7);
  return site;
}

constexpr const char* kRigColumns =
    "rig_id, rover_id, name, left_width, left_height, left_fx_px, left_fy_px, left_cx_px, left_cy_px, "
    "left_distortion, right_width, right_height, right_fx_px, right_fy_px, right_cx_px, right_cy_px, "
    "right_distortion, T_right_left, T_body_left, profile, profile_json, left_model_type, left_model_json, right_model_type, right_model_json";

PinholeIntrinsics ReadIntrinsics(const Statement& s, int first, const std::string& what) {
  PinholeIntrinsics k;
  k.width = static_cast<int>(s.Int(first));
  k.height = static_cast<int>(s.Int(first + 1));
  k.fx = s.Double(first + 2);
  k.fy = s.Double(first + 3);
  k.cx = s.Double(first + 4);
  k.cy = s.Double(first + 5);
  k.distortion = DecodeDistortion(s.Blob(first + 6), what);
  return k;
}

RigRecord ReadRig(const Statement& s) {
  RigRecord record;
  record.id = RigId{s.Int(0)};
  record.rover_id = RoverId{s.Int(1)};
  record.rig.name = s.Text(2);
  const std::string what = "camera_rigs row " + std::to_string(record.id.value);
  record.rig.left = ReadIntrinsics(s, 3, what + " left_distortion");
  record.rig.right = ReadIntrinsics(s, 10, what + " right_distortion");
  record.rig.T_right_left = DecodePose(s.Blob(17), what + " T_right_left");
  record.rig.T_body_left = DecodePose(s.Blob(18), what + " T_body_left");
  if (!s.IsNull(19)) record.profile = s.Text(19);
  if (!s.IsNull(20)) record.profile_json = s.Text(20);
  if (!s.IsNull(21) && s.Text(21) != "pinhole") {
    // The models are of the rectified pair's image size (schema/0020_rig_camera_models.sql).
    auto model = [&](int type_column, const PinholeIntrinsics& size) {
      nlohmann::json j = nlohmann::json::parse(s.Text(type_column + 1));
      j["model"] = s.Text(type_column);
      j["width"] = size.width;
      j["height"] = size.height;
      return CahvModelFromJson(j);
    };
    try {
      record.rig.left_model = model(21, record.rig.left);
      record.rig.right_model = model(23, record.rig.right);
    } catch (const std::exception& e) {  // a parse error or InputError
      throw StoreError(what + " camera models: " + e.what());
    }
  }
  return record;
}

constexpr const char* kTraverseColumns =
    "traverse_id, name, site_id, rover_id, source_dir, manifest_sha256, frames_expected, primary_rig";

TraverseRecord ReadTraverse(const Statement& s) {
  TraverseRecord t;
  t.id = TraverseId{s.Int(0)};
  t.name = s.Text(1);
  t.site_id = SiteId{s.Int(2)};
  t.rover_id = RoverId{s.Int(3)};
  t.source_dir = s.Text(4);
  t.manifest_sha256 = s.Text(5);
  t.frames_expected = static_cast<int>(s.Int(6));
  if (!s.IsNull(7)) t.primary_rig = s.Text(7);
  return t;
}

constexpr const char* kTileColumns =
    "tile_id, kind, path, sha256, driver, crs_wkt, geotransform, width, height, band_count, pixel_scale_m, "
    "dem_tile_id, sun_azimuth_deg, sun_elevation_deg";

TileRecord ReadTile(const Statement& s) {
  TileRecord t;
  t.id = TileId{s.Int(0)};
  t.kind = s.Text(1);
  t.path = s.Text(2);
  t.sha256 = s.Text(3);
  t.driver = s.Text(4);
  t.crs_wkt = s.Text(5);
  t.geotransform = DecodeArray<double>(s.Blob(6), "orbital_tiles.geotransform of tile " + std::to_string(t.id.value));
  t.width = static_cast<int>(s.Int(7));
  t.height = static_cast<int>(s.Int(8));
  t.band_count = static_cast<int>(s.Int(9));
  t.pixel_scale_m = s.Double(10);
  if (!s.IsNull(11)) t.dem_tile_id = TileId{s.Int(11)};
  t.sun_azimuth_deg = s.OptionalDouble(12);
  t.sun_elevation_deg = s.OptionalDouble(13);
  return t;
}

constexpr const char* kFrameInfoColumns =
    "frame_id, traverse_id, rig_id, sol, timestamp_s, left_sha256, right_sha256, "
    "prior_x_m, prior_y_m, prior_z_m, prior_qw, prior_qx, prior_qy, prior_qz, "
    "truth_x_m, truth_y_m, truth_z_m, truth_qw, truth_qx, truth_qy, truth_qz";

FrameInfo ReadFrameInfo(const Statement& s) {
  FrameInfo f;
  f.id = FrameId{s.Int(0)};
  f.traverse_id = TraverseId{s.Int(1)};
  f.rig_id = RigId{s.Int(2)};
  f.sol = static_cast<int>(s.Int(3));
  f.timestamp_s = s.Double(4);
  f.left_sha256 = s.Text(5);
  f.right_sha256 = s.Text(6);
  f.T_site_body_prior = ReadOptionalPose(s, 7);
  f.T_site_body_truth = ReadOptionalPose(s, 14);
  return f;
}

// PostGIS keeps SRIDs below 999000; a store's tiles take 900000 + tile_id.
constexpr std::int64_t kTileSridBase = 900000;
constexpr std::int64_t kMaxUserSrid = 998999;
// spatial_ref_sys.srtext is a varchar(2048).
constexpr std::size_t kMaxSrtext = 2048;

// PostgreSQL: the tile's CRS in spatial_ref_sys as SRID 900000 + tile_id (srtext the WKT GDAL
// read, proj4text GDAL's PROJ string of it) and the tile's footprint in it, so that PostGIS and
// QGIS place the geometry columns of schema/postgresql/0020_baseline.sql.
void RegisterTileCrs(Database& db, TileId id, const TileRecord& t) {
  const std::int64_t srid = kTileSridBase + id.value;
  if (srid > kMaxUserSrid) {
    throw StoreError(db.path() + ": tile " + std::to_string(id.value) + " has no PostGIS SRID (900000 + tile_id must stay below " +
                     std::to_string(kMaxUserSrid + 1) + ")");
  }
  std::string proj4;
  std::string srtext = t.crs_wkt;
  try {
    const CrsConverter crs(t.crs_wkt);
    proj4 = crs.Proj4();
    if (srtext.size() > kMaxSrtext) srtext = crs.Wkt();  // WKT1 is shorter than WKT2
  } catch (const InputError&) {
    // Not a projected CRS GDAL converts: srtext alone tells PostGIS what it is.
  }
  auto s = db.Cached(
      "INSERT INTO spatial_ref_sys (srid, auth_name, auth_srid, srtext, proj4text) VALUES (?, 'rovernav', ?, ?, ?) "
      "ON CONFLICT (srid) DO UPDATE SET auth_name = excluded.auth_name, auth_srid = excluded.auth_srid, "
      "srtext = excluded.srtext, proj4text = excluded.proj4text");
  s->Bind(1, srid).Bind(2, id.value);
  if (srtext.size() <= kMaxSrtext) {
    s->Bind(3, srtext);
  } else {
    s->BindNull(3);
  }
  s->Bind(4, proj4).Run();
  if (t.geotransform.size() != 6) return;
  // The raster's outer corners (GDAL's geotransform maps pixel corners).
  const auto& g = t.geotransform;
  auto corner = [&](double col, double row) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "%.17g %.17g", g[0] + col * g[1] + row * g[2], g[3] + col * g[4] + row * g[5]);
    return std::string(buffer);
  };
  const double w = t.width, h = t.height;
  const std::string polygon = "POLYGON((" + corner(0, 0) + ", " + corner(w, 0) + ", " + corner(w, h) + ", " + corner(0, h) +
                              ", " + corner(0, 0) + "))";
  auto footprint = db.Cached("UPDATE orbital_tiles SET footprint = ST_GeomFromText(?, ?) WHERE tile_id = ?");
  footprint->Bind(1, polygon).Bind(2, srid).Bind(3, id.value).Run();
}

}  // namespace

Store::Store(const std::string& path, OpenMode mode) : db_(std::make_unique<Database>(path, mode)) {
  if (mode == OpenMode::kReadWrite) {
    Migrate(*db_);
    db_->ShareWriterLock();
  } else {
    CheckSchemaCurrent(*db_);
  }
}

int Store::schema_version() { return SchemaVersion(*db_); }

SiteId Store::InsertSite(const SiteRecord& site) {
  auto s = db_->Cached(
      "INSERT INTO sites (name, body, a_m, inv_f, origin_lat_deg, origin_lon_deg, origin_height_m) "
      "VALUES (?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, site.name).Bind(2, site.body).Bind(3, site.a_m).Bind(4, site.inv_f);
  s->Bind(5, site.origin_lat_deg).Bind(6, site.origin_lon_deg).Bind(7, site.origin_height_m).Run();
  return SiteId{db_->LastInsertRowId()};
}

std::optional<SiteRecord> Store::FindSite(const std::string& name) {
  auto s = db_->Cached(std::string("SELECT ") + kSiteColumns + " FROM sites WHERE name = ?");
  s->Bind(1, name);
  if (!s->Step()) return std::nullopt;
  return ReadSite(*s);
}

SiteRecord Store::GetSite(SiteId id) {
  auto s = db_->Cached(std::string("SELECT ") + kSiteColumns + " FROM sites WHERE site_id = ?");
  s->Bind(1, id.value);
  if (!s->Step()) throw NotFoundError("no site with id " + std::to_string(id.value));
  return ReadSite(*s);
}

std::vector<SiteRecord> Store::ListSites() {
  auto s = db_->Cached(std::string("SELECT ") + kSiteColumns + " FROM sites ORDER BY site_id");
  std::vector<SiteRecord> sites;
  while (s->Step()) sites.push_back(ReadSite(*s));
  return sites;
}

RoverId Store::InsertRover(const std::string& name) {
  auto s = db_->Cached("INSERT INTO rovers (name) VALUES (?)");
  s->Bind(1, name).Run();
  return RoverId{db_->LastInsertRowId()};
}

std::optional<RoverRecord> Store::FindRover(const std::string& name) {
  auto s = db_->Cached("SELECT rover_id, name FROM rovers WHERE name = ?");
  s->Bind(1, name);
  if (!s->Step()) return std::nullopt;
  return RoverRecord{RoverId{s->Int(0)}, s->Text(1)};
}

RigId Store::InsertRig(RoverId rover, const StereoRig& rig, const std::string& profile, const std::string& profile_json) {
  auto s = db_->Cached(
      "INSERT INTO camera_rigs (rover_id, name, left_width, left_height, left_fx_px, left_fy_px, left_cx_px, "
      "left_cy_px, left_distortion, right_width, right_height, right_fx_px, right_fy_px, right_cx_px, "
      "right_cy_px, right_distortion, T_right_left, T_body_left, baseline_m, profile, profile_json, left_model_type, "
      "left_model_json, right_model_type, right_model_json) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, rover.value).Bind(2, rig.name);
  int column = 3;
  for (const PinholeIntrinsics* k : {&rig.left, &rig.right}) {
    s->Bind(column, k->width).Bind(column + 1, k->height);
    s->Bind(column + 2, k->fx).Bind(column + 3, k->fy).Bind(column + 4, k->cx).Bind(column + 5, k->cy);
    s->Bind(column + 6, EncodeDistortion(k->distortion));
    column += 7;
  }
  s->Bind(17, EncodePose(rig.T_right_left)).Bind(18, EncodePose(rig.T_body_left)).Bind(19, rig.BaselineM());
  if (profile.empty()) s->BindNull(20).BindNull(21);
  else s->Bind(20, profile).Bind(21, profile_json);
  if (rig.left_model && rig.right_model) {
    int model_column = 22;
    for (const CahvModel* model : {&*rig.left_model, &*rig.right_model}) {
      if (model->width != rig.left.width || model->height != rig.left.height) {
        throw InputError("rig '" + rig.name + "': camera models of another size than the rectified pair");
      }
      nlohmann::json vectors = CahvModelToJson(*model);
      for (const char* key : {"model", "width", "height"}) vectors.erase(key);
      s->Bind(model_column, ToString(model->type)).Bind(model_column + 1, vectors.dump());
      model_column += 2;
    }
  } else {
    int model_column = 22;
    for (const PinholeIntrinsics* k : {&rig.left, &rig.right}) {
      const nlohmann::json intrinsics = {{"width", k->width}, {"height", k->height}, {"fx", k->fx},
                                         {"fy", k->fy},       {"cx", k->cx},         {"cy", k->cy}};
      s->Bind(model_column, std::string("pinhole")).Bind(model_column + 1, intrinsics.dump());
      model_column += 2;
    }
  }
  s->Run();
  return RigId{db_->LastInsertRowId()};
}

std::optional<RigRecord> Store::FindRig(RoverId rover, const std::string& name) {
  auto s = db_->Cached(std::string("SELECT ") + kRigColumns + " FROM camera_rigs WHERE rover_id = ? AND name = ?");
  s->Bind(1, rover.value).Bind(2, name);
  if (!s->Step()) return std::nullopt;
  return ReadRig(*s);
}

RigRecord Store::GetRig(RigId id) {
  auto s = db_->Cached(std::string("SELECT ") + kRigColumns + " FROM camera_rigs WHERE rig_id = ?");
  s->Bind(1, id.value);
  if (!s->Step()) throw NotFoundError("no camera rig with id " + std::to_string(id.value));
  return ReadRig(*s);
}

std::vector<RigRecord> Store::ListRigs(RoverId rover) {
  auto s = db_->Cached(std::string("SELECT ") + kRigColumns + " FROM camera_rigs WHERE rover_id = ? ORDER BY rig_id");
  s->Bind(1, rover.value);
  std::vector<RigRecord> rigs;
  while (s->Step()) rigs.push_back(ReadRig(*s));
  return rigs;
}

TraverseId Store::InsertTraverse(const TraverseRecord& t) {
  auto s = db_->Cached(
      "INSERT INTO traverses (name, site_id, rover_id, source_dir, manifest_sha256, frames_expected, primary_rig) "
      "VALUES (?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, t.name).Bind(2, t.site_id.value).Bind(3, t.rover_id.value).Bind(4, t.source_dir);
  s->Bind(5, t.manifest_sha256).Bind(6, t.frames_expected);
  if (t.primary_rig.empty()) s->BindNull(7);
  else s->Bind(7, t.primary_rig);
  s->Run();
  return TraverseId{db_->LastInsertRowId()};
}

std::optional<TraverseRecord> Store::FindTraverse(const std::string& name) {
  auto s = db_->Cached(std::string("SELECT ") + kTraverseColumns + " FROM traverses WHERE name = ?");
  s->Bind(1, name);
  if (!s->Step()) return std::nullopt;
  return ReadTraverse(*s);
}

TraverseRecord Store::GetTraverse(TraverseId id) {
  auto s = db_->Cached(std::string("SELECT ") + kTraverseColumns + " FROM traverses WHERE traverse_id = ?");
  s->Bind(1, id.value);
  if (!s->Step()) throw NotFoundError("no traverse with id " + std::to_string(id.value));
  return ReadTraverse(*s);
}

std::vector<TraverseRecord> Store::ListTraverses() {
  auto s = db_->Cached(std::string("SELECT ") + kTraverseColumns + " FROM traverses ORDER BY traverse_id");
  std::vector<TraverseRecord> traverses;
  while (s->Step()) traverses.push_back(ReadTraverse(*s));
  return traverses;
}

TraverseRecord Store::ResolveTraverse(const std::string& name) {
  if (!name.empty()) {
    auto found = FindTraverse(name);
    if (!found) throw InputError(db_->path() + ": no traverse named '" + name + "'");
    return *found;
  }
  auto all = ListTraverses();
  if (all.size() == 1) return all.front();
  if (all.empty()) throw InputError(db_->path() + ": the store holds no traverse; run rovernav ingest first");
  throw InputError(db_->path() + ": the store holds " + std::to_string(all.size()) +
                   " traverses; choose one with --traverse");
}

RigRecord Store::ResolveRig(const TraverseRecord& traverse, const std::string& rig_name) {
  if (rig_name.empty()) return PrimaryRig(traverse);
  auto rig = FindRig(traverse.rover_id, rig_name);
  if (!rig) throw InputError(db_->path() + ": traverse '" + traverse.name + "' has no rig named '" + rig_name + "'");
  return *rig;
}

RigRecord Store::PrimaryRig(const TraverseRecord& traverse) {
  if (!traverse.primary_rig.empty()) {
    auto rig = FindRig(traverse.rover_id, traverse.primary_rig);
    if (!rig)
      throw StoreError(db_->path() + ": traverse '" + traverse.name + "' names primary rig '" + traverse.primary_rig +
                       "', which its rover does not have");
    return *rig;
  }
  // Stores made before schema 0017 record none: the first rig (lowest id) with frames of the traverse.
  auto s = db_->Cached("SELECT MIN(rig_id) FROM frames WHERE traverse_id = ?");
  s->Bind(1, traverse.id.value);
  if (!s->Step() || s->IsNull(0)) throw InputError(db_->path() + ": traverse '" + traverse.name + "' has no frames");
  return GetRig(RigId{s->Int(0)});
}

FrameId Store::InsertFrame(const FrameRecord& f) {
  auto s = db_->Cached(
      "INSERT INTO frames (traverse_id, rig_id, sol, timestamp_s, left_sha256, "
      "right_sha256, left_path, right_path, width, height, bit_depth, channels, "
      "prior_x_m, prior_y_m, prior_z_m, prior_qw, prior_qx, prior_qy, prior_qz, "
      "truth_x_m, truth_y_m, truth_z_m, truth_qw, truth_qx, truth_qy, truth_qz) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, f.traverse_id.value).Bind(2, f.rig_id.value).Bind(3, f.sol).Bind(4, f.timestamp_s);
  s->Bind(5, f.left_sha256).Bind(6, f.right_sha256).Bind(7, f.left_path).Bind(8, f.right_path);
  s->Bind(9, f.width).Bind(10, f.height).Bind(11, f.bit_depth).Bind(12, f.channels);
  BindOptionalPose(*s, 13, f.T_site_body_prior);
  BindOptionalPose(*s, 20, f.T_site_body_truth);
  s->Run();
  const FrameId id{db_->LastInsertRowId()};
  // The bytes live apart from the metadata (schema/0008_frame_images.sql).
  auto images = db_->Cached("INSERT INTO frame_images (frame_id, left_image, right_image) VALUES (?, ?, ?)");
  images->Bind(1, id.value);
  images->Bind(2, std::span<const std::uint8_t>(f.left_image)).Bind(3, std::span<const std::uint8_t>(f.right_image));
  images->Run();
  return id;
}

std::optional<FrameId> Store::FindFrame(TraverseId traverse, RigId rig, double timestamp_s) {
  auto s = db_->Cached("SELECT frame_id FROM frames WHERE traverse_id = ? AND rig_id = ? AND timestamp_s = ?");
  s->Bind(1, traverse.value).Bind(2, rig.value).Bind(3, timestamp_s);
  if (!s->Step()) return std::nullopt;
  return FrameId{s->Int(0)};
}

FrameRecord Store::GetFrame(FrameId id) {
  auto s = db_->Cached(std::string("SELECT ") + kFrameInfoColumns +
                       ", left_image, right_image, left_path, right_path, width, height, bit_depth, channels "
                       "FROM frames JOIN frame_images USING (frame_id) WHERE frame_id = ?");
  s->Bind(1, id.value);
  if (!s->Step()) throw NotFoundError("no frame with id " + std::to_string(id.value));
  const FrameInfo info = ReadFrameInfo(*s);
  FrameRecord f;
  f.id = info.id;
  f.traverse_id = info.traverse_id;
  f.rig_id = info.rig_id;
  f.sol = info.sol;
  f.timestamp_s = info.timestamp_s;
  f.left_sha256 = info.left_sha256;
  f.right_sha256 = info.right_sha256;
  f.T_site_body_prior = info.T_site_body_prior;
  f.T_site_body_truth = info.T_site_body_truth;
  f.left_image = s->Blob(21);
  f.right_image = s->Blob(22);
  f.left_path = s->Text(23);
  f.right_path = s->Text(24);
  f.width = static_cast<int>(s->Int(25));
  f.height = static_cast<int>(s->Int(26));
  f.bit_depth = static_cast<int>(s->Int(27));
  f.channels = static_cast<int>(s->Int(28));
  return f;
}

std::vector<FrameInfo> Store::ListFrames(TraverseId traverse, std::optional<RigId> rig) {
  auto s = db_->Cached(std::string("SELECT ") + kFrameInfoColumns +
                       " FROM frames WHERE traverse_id = ?1 AND rig_id = COALESCE(?2, rig_id) "
                       "ORDER BY timestamp_s, rig_id");
  s->Bind(1, traverse.value);
  if (rig) {
    s->Bind(2, rig->value);
  } else {
    s->BindNull(2);
  }
  std::vector<FrameInfo> frames;
  while (s->Step()) frames.push_back(ReadFrameInfo(*s));
  return frames;
}

int Store::CountFrames(TraverseId traverse) {
  auto s = db_->Cached("SELECT count(*) FROM frames WHERE traverse_id = ?");
  s->Bind(1, traverse.value);
  s->Step();
  return static_cast<int>(s->Int(0));
}

TileId Store::InsertTile(const TileRecord& t) {
  auto s = db_->Cached(
      "INSERT INTO orbital_tiles (kind, path, sha256, driver, crs_wkt, geotransform, width, height, band_count, "
      "pixel_scale_m, dem_tile_id, sun_azimuth_deg, sun_elevation_deg) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, t.kind).Bind(2, t.path).Bind(3, t.sha256).Bind(4, t.driver).Bind(5, t.crs_wkt);
  s->Bind(6, EncodeArray<double>(t.geotransform, {static_cast<std::uint32_t>(t.geotransform.size())}));
  s->Bind(7, t.width).Bind(8, t.height).Bind(9, t.band_count).Bind(10, t.pixel_scale_m);
  if (t.dem_tile_id) {
    s->Bind(11, t.dem_tile_id->value);
  } else {
    s->BindNull(11);
  }
  s->Bind(12, t.sun_azimuth_deg).Bind(13, t.sun_elevation_deg);
  s->Run();
  const TileId id{db_->LastInsertRowId()};
  if (db_->dialect() == Dialect::kPostgres) RegisterTileCrs(*db_, id, t);
  return id;
}

std::optional<TileRecord> Store::FindTileBySha256(const std::string& sha256) {
  auto s = db_->Cached(std::string("SELECT ") + kTileColumns + " FROM orbital_tiles WHERE sha256 = ?");
  s->Bind(1, sha256);
  if (!s->Step()) return std::nullopt;
  return ReadTile(*s);
}

TileRecord Store::GetTile(TileId id) {
  auto s = db_->Cached(std::string("SELECT ") + kTileColumns + " FROM orbital_tiles WHERE tile_id = ?");
  s->Bind(1, id.value);
  if (!s->Step()) throw NotFoundError("no orbital tile with id " + std::to_string(id.value));
  return ReadTile(*s);
}

std::vector<TileRecord> Store::ListTiles() {
  auto s = db_->Cached(std::string("SELECT ") + kTileColumns + " FROM orbital_tiles ORDER BY tile_id");
  std::vector<TileRecord> tiles;
  while (s->Step()) tiles.push_back(ReadTile(*s));
  return tiles;
}

}  // namespace rovernav::store
