#include "io/traverse_manifest.h"

#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/sha256.h"
#include "geometry/cahv_rectify.h"

namespace rovernav::io {
namespace {

using nlohmann::json;

class ManifestReader {
 public:
  explicit ManifestReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& where, const std::string& problem) const {
    throw InputError(file_ + ": " + where + ": " + problem);
  }

  const json& Field(const json& object, const std::string& key, const std::string& where) const {
    if (!object.is_object()) Fail(where, "expected an object");
    auto it = object.find(key);
    if (it == object.end()) Fail(where, "missing field '" + key + "'");
    return *it;
  }

  double Number(const json& object, const std::string& key, const std::string& where) const {
    const json& value = Field(object, key, where);
    if (!value.is_number()) Fail(where + "." + key, "expected a number");
    const double number = value.get<double>();
    if (!std::isfinite(number)) Fail(where + "." + key, "not a finite number");
    return number;
  }

  // A whole number an int holds (casting 1e300 to int is undefined).
  int Integer(const json& object, const std::string& key, const std::string& where) const {
    const double number = Number(object, key, where);
    if (number != std::floor(number) || std::abs(number) > std::numeric_limits<int>::max()) {
      Fail(where + "." + key, "expected a whole number of at most 2^31");
    }
    return static_cast<int>(number);
  }

  std::string Text(const json& object, const std::string& key, const std::string& where) const {
    const json& value = Field(object, key, where);
    if (!value.is_string() || value.get<std::string>().empty()) Fail(where + "." + key, "expected a non-empty string");
    return value.get<std::string>();
  }

  std::vector<double> Numbers(const json& value, std::size_t count, const std::string& where) const {
    if (!value.is_array() || value.size() != count) {
      Fail(where, "expected an array of " + std::to_string(count) + " numbers");
    }
    std::vector<double> numbers;
    for (const json& item : value) {
      // NaN cannot be written in JSON; null is how some tools write it: refuse both.
      if (!item.is_number()) Fail(where, "expected numbers (NaN or null is not a valid calibration value)");
      const double number = item.get<double>();
      if (!std::isfinite(number)) Fail(where, "not a finite number");
      numbers.push_back(number);
    }
    return numbers;
  }

  Rigid3d Pose(const json& value, const std::string& where) const {
    const auto position = Numbers(Field(value, "position", where), 3, where + ".position");
    const auto q = Numbers(Field(value, "quaternion_wxyz", where), 4, where + ".quaternion_wxyz");
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (std::abs(norm - 1.0) > 1e-3) Fail(where + ".quaternion_wxyz", "not a unit quaternion (norm " + std::to_string(norm) + ")");
    return MakeRigid({position[0], position[1], position[2]}, Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
  }

  PinholeIntrinsics Intrinsics(const json& value, const std::string& where) const {
    PinholeIntrinsics k;
    k.width = Integer(value, "width", where);
    k.height = Integer(value, "height", where);
    k.fx = Number(value, "fx", where);
    k.fy = Number(value, "fy", where);
    k.cx = Number(value, "cx", where);
    k.cy = Number(value, "cy", where);
    if (value.contains("distortion")) {
      const auto d = Numbers(value["distortion"], 5, where + ".distortion");
      for (int i = 0; i < 5; ++i) k.distortion[i] = d[i];
    }
    const std::string problem = k.Validate();
    if (!problem.empty()) Fail(where, problem);
    return k;
  }

  CahvModel CameraModelOf(const json& value, const std::string& where) const {
    try {
      return CahvModelFromJson(value);
    } catch (const InputError& e) {
      Fail(where, e.what());
    }
  }

 private:
  std::string file_;
};

// A path inside the traverse directory: relative, no "..", no root.
void CheckContainedPath(const ManifestReader& reader, const std::string& path, const std::string& where) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) {
    reader.Fail(where, "image path '" + path + "' is absolute; paths must stay inside the traverse directory");
  }
  for (const auto& part : p) {
    if (part == "..") reader.Fail(where, "image path '" + path + "' escapes the traverse directory");
  }
}

json PoseJson(const Rigid3d& T) {
  const Eigen::Quaterniond q = RotationOf(T);
  return {{"position", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

json IntrinsicsJson(const PinholeIntrinsics& k) {
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
          {"distortion", {k.distortion[0], k.distortion[1], k.distortion[2], k.distortion[3], k.distortion[4]}}};
}

}  // namespace

const StereoRig* TraverseManifest::FindRig(const std::string& rig_name) const {
  for (const StereoRig& rig : rigs) {
    if (rig.name == rig_name) return &rig;
  }
  return nullptr;
}

TraverseManifest ReadTraverseManifest(const std::filesystem::path& directory) {
  TraverseManifest manifest;
  manifest.directory = directory;
  manifest.manifest_path = directory / "traverse.json";
  if (!std::filesystem::is_directory(directory)) {
    throw InputError(directory.string() + ": not a directory (expected a traverse directory with traverse.json)");
  }
  if (!std::filesystem::exists(manifest.manifest_path)) {
    throw InputError(manifest.manifest_path.string() + ": missing (a traverse directory needs traverse.json)");
  }
  const std::string text = ReadFileText(manifest.manifest_path);
  manifest.manifest_sha256 = Sha256Hex({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
  const ManifestReader reader(manifest.manifest_path.string());
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number too large
    throw InputError(manifest.manifest_path.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!root.is_object()) reader.Fail("top level", "expected an object");
  if (root.contains("format") && root["format"] != "rovernav-traverse/1") {
    reader.Fail("format", "unsupported format (expected rovernav-traverse/1)");
  }
  manifest.name = reader.Text(root, "name", "top level");

  const json& site = reader.Field(root, "site", "top level");
  manifest.site.name = reader.Text(site, "name", "site");
  manifest.site.body = reader.Text(site, "body", "site");
  if (manifest.site.body != "Mars" && manifest.site.body != "Earth") reader.Fail("site.body", "must be Mars or Earth");
  manifest.site.a_m = reader.Number(site, "a_m", "site");
  manifest.site.inv_f = reader.Number(site, "inv_f", "site");
  if (manifest.site.a_m <= 0) reader.Fail("site.a_m", "must be positive");
  if (manifest.site.inv_f < 0) reader.Fail("site.inv_f", "must be >= 0 (0 = sphere)");
  const json& origin = reader.Field(site, "origin", "site");
  manifest.site.origin_lat_deg = reader.Number(origin, "lat_deg", "site.origin");
  manifest.site.origin_lon_deg = reader.Number(origin, "lon_deg", "site.origin");
  manifest.site.origin_height_m = reader.Number(origin, "height_m", "site.origin");
  if (std::abs(manifest.site.origin_lat_deg) > 90) reader.Fail("site.origin.lat_deg", "outside [-90, 90]");

  manifest.rover_name = reader.Text(reader.Field(root, "rover", "top level"), "name", "rover");

  const json& rigs = reader.Field(root, "rigs", "top level");
  if (!rigs.is_array() || rigs.empty()) reader.Fail("rigs", "expected a non-empty array");
  for (std::size_t i = 0; i < rigs.size(); ++i) {
    const std::string where = "rigs[" + std::to_string(i) + "]";
    StereoRig rig;
    rig.name = reader.Text(rigs[i], "name", where);
    if (manifest.FindRig(rig.name)) reader.Fail(where, "duplicate rig name '" + rig.name + "'");
    const json& left = reader.Field(rigs[i], "left", where);
    if (left.is_object() && left.contains("model")) {
      // CAHV-family eyes carry their own poses (in the body frame); the pinhole pair is derived.
      for (const char* key : {"T_right_left", "T_body_left"}) {
        if (rigs[i].contains(key)) {
          reader.Fail(where + "." + key, "not allowed for CAHV-family cameras (their vectors are in the body frame)");
        }
      }
      const CahvModel left_model = reader.CameraModelOf(left, where + ".left");
      const CahvModel right_model = reader.CameraModelOf(reader.Field(rigs[i], "right", where), where + ".right");
      try {
        rig = CahvStereoRig(rig.name, left_model, right_model);
      } catch (const InputError& e) {
        reader.Fail(where, e.what());
      }
    } else {
      rig.left = reader.Intrinsics(left, where + ".left");
      rig.right = reader.Intrinsics(reader.Field(rigs[i], "right", where), where + ".right");
      rig.T_right_left = reader.Pose(reader.Field(rigs[i], "T_right_left", where), where + ".T_right_left");
      rig.T_body_left = reader.Pose(reader.Field(rigs[i], "T_body_left", where), where + ".T_body_left");
    }
    const std::string problem = rig.Validate();
    if (!problem.empty()) reader.Fail(where, problem);
    if (rigs[i].contains("profile")) {
      manifest.rig_profiles[rig.name] = reader.Text(rigs[i], "profile", where);
    }
    manifest.rigs.push_back(rig);
  }
  manifest.primary_rig = manifest.rigs.front().name;
  if (root.contains("primary_rig")) {
    manifest.primary_rig = reader.Text(root, "primary_rig", "top level");
    if (!manifest.FindRig(manifest.primary_rig))
      reader.Fail("primary_rig", "names no rig of rigs ('" + manifest.primary_rig + "')");
  }

  const json& frames = reader.Field(root, "frames", "top level");
  if (!frames.is_array()) reader.Fail("frames", "expected an array");
  std::map<std::string, double> last_timestamp_by_rig;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string where = "frames[" + std::to_string(i) + "]";
    ManifestFrame frame;
    frame.rig = reader.Text(frames[i], "rig", where);
    if (!manifest.FindRig(frame.rig)) reader.Fail(where, "unknown rig '" + frame.rig + "'");
    frame.sol = reader.Integer(frames[i], "sol", where);
    if (frame.sol < 0) reader.Fail(where + ".sol", "must be a non-negative integer");
    frame.timestamp_s = reader.Number(frames[i], "timestamp_s", where);
    frame.left_path = reader.Text(frames[i], "left", where);
    frame.right_path = reader.Text(frames[i], "right", where);
    CheckContainedPath(reader, frame.left_path, where + ".left");
    CheckContainedPath(reader, frame.right_path, where + ".right");
    if (frames[i].contains("prior_pose")) frame.T_site_body_prior = reader.Pose(frames[i]["prior_pose"], where + ".prior_pose");
    if (frames[i].contains("truth_pose")) frame.T_site_body_truth = reader.Pose(frames[i]["truth_pose"], where + ".truth_pose");
    auto last = last_timestamp_by_rig.find(frame.rig);
    if (last != last_timestamp_by_rig.end()) {
      if (frame.timestamp_s == last->second) {
        reader.Fail(where, "duplicate frame: rig '" + frame.rig + "' already has a frame at timestamp_s " +
                               std::to_string(frame.timestamp_s));
      }
      if (frame.timestamp_s < last->second) {
        reader.Fail(where, "timestamps go backwards for rig '" + frame.rig + "' (" + std::to_string(frame.timestamp_s) +
                               " after " + std::to_string(last->second) + ")");
      }
    }
    last_timestamp_by_rig[frame.rig] = frame.timestamp_s;
    manifest.frames.push_back(std::move(frame));
  }
  return manifest;
}

void WriteTraverseManifest(const TraverseManifest& manifest, const std::filesystem::path& manifest_path) {
  json root;
  root["format"] = "rovernav-traverse/1";
  root["name"] = manifest.name;
  root["site"] = {{"name", manifest.site.name},
                  {"body", manifest.site.body},
                  {"a_m", manifest.site.a_m},
                  {"inv_f", manifest.site.inv_f},
                  {"origin",
                   {{"lat_deg", manifest.site.origin_lat_deg},
                    {"lon_deg", manifest.site.origin_lon_deg},
                    {"height_m", manifest.site.origin_height_m}}}};
  root["rover"] = {{"name", manifest.rover_name}};
  root["rigs"] = json::array();
  for (const StereoRig& rig : manifest.rigs) {
    if (rig.left_model && rig.right_model) {
      root["rigs"].push_back(
          {{"name", rig.name}, {"left", CahvModelToJson(*rig.left_model)}, {"right", CahvModelToJson(*rig.right_model)}});
    } else {
      root["rigs"].push_back({{"name", rig.name},
                              {"left", IntrinsicsJson(rig.left)},
                              {"right", IntrinsicsJson(rig.right)},
                              {"T_right_left", PoseJson(rig.T_right_left)},
                              {"T_body_left", PoseJson(rig.T_body_left)}});
    }
    if (auto profile = manifest.rig_profiles.find(rig.name); profile != manifest.rig_profiles.end())
      root["rigs"].back()["profile"] = profile->second;
  }
  if (!manifest.primary_rig.empty() && !manifest.rigs.empty() && manifest.primary_rig != manifest.rigs.front().name)
    root["primary_rig"] = manifest.primary_rig;
  root["frames"] = json::array();
  for (const ManifestFrame& frame : manifest.frames) {
    json item = {{"rig", frame.rig},
                 {"sol", frame.sol},
                 {"timestamp_s", frame.timestamp_s},
                 {"left", frame.left_path},
                 {"right", frame.right_path}};
    if (frame.T_site_body_prior) item["prior_pose"] = PoseJson(*frame.T_site_body_prior);
    if (frame.T_site_body_truth) item["truth_pose"] = PoseJson(*frame.T_site_body_truth);
    root["frames"].push_back(std::move(item));
  }
  WriteFileAtomic(manifest_path, root.dump(1) + "\n");
}

}  // namespace rovernav::io
