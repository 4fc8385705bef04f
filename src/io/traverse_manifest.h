#pragma once
// Parses and checks traverse.json (docs/formats.md). Every problem is an InputError that names
// the manifest (or the image) and says what is wrong.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geometry/stereo_rig.h"
#include "geometry/transform.h"

namespace rovernav::io {

struct ManifestSite {
  std::string name;
  std::string body;  // Mars or Earth
  double a_m = 0;
  double inv_f = 0;
  double origin_lat_deg = 0, origin_lon_deg = 0, origin_height_m = 0;
};

struct ManifestFrame {
  std::string rig;
  int sol = 0;
  double timestamp_s = 0;
  std::string left_path, right_path;  // relative to the traverse directory, checked not to escape it
  std::optional<Rigid3d> T_site_body_prior;
  std::optional<Rigid3d> T_site_body_truth;
};

struct TraverseManifest {
  std::filesystem::path directory;
  std::filesystem::path manifest_path;
  std::string manifest_sha256;
  std::string name;
  ManifestSite site;
  std::string rover_name;
  std::vector<StereoRig> rigs;
  // rigs[i].profile: the sensor profile a rig carries (datasets/profiles/NAME.json), by rig name.
  std::map<std::string, std::string> rig_profiles;
  std::string primary_rig;  // the rig stages default to: top-level primary_rig, else rigs[0]
  std::vector<ManifestFrame> frames;

  const StereoRig* FindRig(const std::string& rig_name) const;
};

// Reads DIR/traverse.json and checks its structure, calibrations, paths, frame order and
// duplicates (not the images: see image_decode.h).
TraverseManifest ReadTraverseManifest(const std::filesystem::path& directory);

// Writes a manifest (the simulator and the KITTI importer produce traverses this way).
void WriteTraverseManifest(const TraverseManifest& manifest, const std::filesystem::path& manifest_path);

}  // namespace rovernav::io
