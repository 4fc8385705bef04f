#pragma once
// Rows of the foundation tables as C++ values (docs/store.md). Ids are typed so that a frame id
// cannot be passed where a rig id is expected.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/stereo_rig.h"
#include "geometry/transform.h"

namespace rovernav::store {

template <typename Tag>
struct Id {
  std::int64_t value = 0;
  friend bool operator==(Id a, Id b) { return a.value == b.value; }
  friend auto operator<=>(Id a, Id b) { return a.value <=> b.value; }
};
using SiteId = Id<struct SiteTag>;
using RoverId = Id<struct RoverTag>;
using RigId = Id<struct RigTag>;
using TraverseId = Id<struct TraverseTag>;
using FrameId = Id<struct FrameTag>;
using TileId = Id<struct TileTag>;

struct SiteRecord {
  SiteId id;
  std::string name;
  std::string body;  // "Mars" or "Earth"
  double a_m = 0;
  double inv_f = 0;  // 0 = sphere
  double origin_lat_deg = 0, origin_lon_deg = 0, origin_height_m = 0;
};

struct RoverRecord {
  RoverId id;
  std::string name;
};

struct RigRecord {
  RigId id;
  RoverId rover_id;
  StereoRig rig;  // name, intrinsics, T_right_left, T_body_left
  std::string profile;       // sensor profile name (datasets/profiles/NAME.json); empty: none
  std::string profile_json;  // that profile as ingested; empty: none
};

struct TraverseRecord {
  TraverseId id;
  std::string name;
  SiteId site_id;
  RoverId rover_id;
  std::string source_dir;
  std::string manifest_sha256;
  int frames_expected = 0;
  std::string primary_rig;  // the rig stages default to; empty in stores made before schema 0017
};

struct FrameRecord {
  FrameId id;
  TraverseId traverse_id;
  RigId rig_id;
  int sol = 0;
  double timestamp_s = 0;
  std::vector<std::uint8_t> left_image;   // bytes as downlinked (PNG, PGM, TIFF)
  std::vector<std::uint8_t> right_image;
  std::string left_sha256, right_sha256;
  std::string left_path, right_path;      // relative to the traverse directory
  int width = 0, height = 0, bit_depth = 8, channels = 1;
  std::optional<Rigid3d> T_site_body_prior;
  std::optional<Rigid3d> T_site_body_truth;
};

// Frame metadata without the image bytes, for listing and planning.
struct FrameInfo {
  FrameId id;
  TraverseId traverse_id;
  RigId rig_id;
  int sol = 0;
  double timestamp_s = 0;
  std::string left_sha256, right_sha256;
  std::optional<Rigid3d> T_site_body_prior;
  std::optional<Rigid3d> T_site_body_truth;
};

struct TileRecord {
  TileId id;
  std::string kind;  // "image" or "dem"
  std::string path;
  std::string sha256;
  std::string driver;
  std::string crs_wkt;
  std::vector<double> geotransform;  // GDAL order, 6 values
  int width = 0, height = 0, band_count = 0;
  double pixel_scale_m = 0;
  std::optional<TileId> dem_tile_id;
  std::optional<double> sun_azimuth_deg, sun_elevation_deg;  // from the image's metadata (schema 0018)
};

}  // namespace rovernav::store
