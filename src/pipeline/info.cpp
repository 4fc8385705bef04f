#include "pipeline/info.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace rovernav::pipeline {

StoreSummary SummarizeStore(store::Store& store) {
  StoreSummary summary;
  summary.path = store.db().path();
  summary.schema_version = store.schema_version();
  summary.sites = store.ListSites();
  summary.tiles = store.ListTiles();
  for (const store::TraverseRecord& traverse : store.ListTraverses()) {
    TraverseSummary t;
    t.name = traverse.name;
    t.site = store.GetSite(traverse.site_id).name;
    t.frames_expected = traverse.frames_expected;
    std::map<std::int64_t, std::string> rig_names;
    std::map<std::string, std::string> rig_profiles;
    for (const store::RigRecord& rig : store.ListRigs(traverse.rover_id)) {
      rig_names[rig.id.value] = rig.rig.name;
      rig_profiles[rig.rig.name] = rig.profile;
    }
    auto rover_name = store.db().Cached("SELECT name FROM rovers WHERE rover_id = ?");
    rover_name->Bind(1, traverse.rover_id.value);
    if (rover_name->Step()) t.rover = rover_name->Text(0);
    std::set<int> sols;
    std::map<std::string, int> per_rig;
    const auto frames = store.ListFrames(traverse.id);
    for (const store::FrameInfo& frame : frames) {
      sols.insert(frame.sol);
      ++per_rig[rig_names[frame.rig_id.value]];
    }
    t.frames = static_cast<int>(frames.size());
    auto cameras = store.db().Cached(
        "SELECT instrument, model_type, count(DISTINCT frame_id) FROM frame_cameras JOIN frames USING (frame_id) "
        "WHERE traverse_id = ? GROUP BY instrument, model_type ORDER BY instrument, model_type");
    cameras->Bind(1, traverse.id.value);
    while (cameras->Step()) {
      t.frames_per_camera.push_back({cameras->Text(0), cameras->Text(1), static_cast<int>(cameras->Int(2))});
    }
    t.sols.assign(sols.begin(), sols.end());
    const std::string primary = frames.empty() ? "" : store.PrimaryRig(traverse).rig.name;
    for (const auto& [rig, count] : per_rig) t.frames_per_rig.push_back({rig, count, rig == primary, rig_profiles[rig]});
    if (!frames.empty()) {
      t.first_timestamp_s = frames.front().timestamp_s;
      t.last_timestamp_s = frames.back().timestamp_s;
    }
    summary.traverses.push_back(std::move(t));
  }
  return summary;
}

std::string FormatStoreSummary(const StoreSummary& summary) {
  std::ostringstream out;
  char line[512];
  out << "store " << summary.path << " (schema version " << summary.schema_version << ")\n";
  out << "sites: " << summary.sites.size() << "\n";
  for (const store::SiteRecord& site : summary.sites) {
    std::snprintf(line, sizeof line, "  %s on %s: origin %.6f N %.6f E, %.1f m (a = %.0f m, 1/f = %g)\n",
                  site.name.c_str(), site.body.c_str(), site.origin_lat_deg, site.origin_lon_deg,
                  site.origin_height_m, site.a_m, site.inv_f);
    out << line;
  }
  out << "traverses: " << summary.traverses.size() << "\n";
  for (const TraverseSummary& t : summary.traverses) {
    std::string sols;
    if (!t.sols.empty()) {
      sols = t.sols.size() == 1 ? std::to_string(t.sols.front())
                                : std::to_string(t.sols.front()) + "-" + std::to_string(t.sols.back());
    }
    std::snprintf(line, sizeof line, "  %s (site %s, rover %s): %d of %d frames, sols %s, t = %.1f..%.1f s\n",
                  t.name.c_str(), t.site.c_str(), t.rover.c_str(), t.frames, t.frames_expected, sols.c_str(),
                  t.first_timestamp_s, t.last_timestamp_s);
    out << line;
    for (const RigFrameCount& rig : t.frames_per_rig) {
      out << "    rig " << rig.rig << ": " << rig.frames << " frames" << (rig.primary ? ", primary (stages default to it)" : "")
          << (rig.profile.empty() ? "" : ", sensor profile " + rig.profile) << "\n";
    }
    for (const CameraFrameCount& camera : t.frames_per_camera) {
      out << "    camera " << camera.instrument << " (" << camera.model_type << "): " << camera.frames << " frames\n";
    }
  }
  out << "orbital tiles: " << summary.tiles.size() << "\n";
  for (const store::TileRecord& tile : summary.tiles) {
    char sun[64] = "";
    if (tile.sun_azimuth_deg)
      std::snprintf(sun, sizeof sun, ", sun azimuth %.1f deg%s", *tile.sun_azimuth_deg,
                    tile.sun_elevation_deg ? (" elevation " + std::to_string(std::lround(*tile.sun_elevation_deg)) + " deg").c_str() : "");
    std::snprintf(line, sizeof line, "  tile %lld (%s, %s): %dx%d px, %d band(s), %.3f m/px%s%s, %s\n",
                  static_cast<long long>(tile.id.value), tile.kind.c_str(), tile.driver.c_str(), tile.width,
                  tile.height, tile.band_count, tile.pixel_scale_m,
                  tile.dem_tile_id ? (", DEM tile " + std::to_string(tile.dem_tile_id->value)).c_str() : "", sun,
                  tile.path.c_str());
    out << line;
  }
  return out.str();
}

}  // namespace rovernav::pipeline
