#include "pipeline/pds_ingest.h"

#include "geometry/cahv_rectify.h"
#include "geometry/site_frames.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "core/sha256.h"
#include "geometry/cahv_rectify.h"
#include "geometry/site_frames.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

// The Mars sphere of most Mars GIS products; mission labels carry no geodetic site origin.
constexpr double kMarsSphereRadiusM = 3396190.0;
// Image bytes kept in memory between the check and the write (beyond it files are read again).
constexpr std::size_t kKeptImageBytesBudget = 256u << 20;

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool IsLabelFile(const fs::path& path) { return Upper(path.extension().string()) == ".LBL"; }

bool IsXmlFile(const fs::path& path) { return Upper(path.extension().string()) == ".XML"; }

bool IsMetadataFile(const fs::path& path) { return EndsWith(path.filename().string(), "-metadata.json"); }

// A data file whose detached label lies beside it is read through that label: a PDS3 `.LBL`, or
// a PDS4 `.xml` (Mars 2020's `.IMG` data files start with an ODL header of their own).
bool HasDetachedLabel(const fs::path& path) {
  for (const std::string& name : {path.filename().string() + ".lbl", path.filename().string() + ".LBL",
                                  path.stem().string() + ".LBL", path.stem().string() + ".lbl"}) {
    if (fs::is_regular_file(path.parent_path() / name)) return true;
  }
  for (const std::string& name : {path.stem().string() + ".xml", path.stem().string() + ".XML"}) {
    if (io::IsPds4Label(path.parent_path() / name)) return true;
  }
  return false;
}

bool HasMetadataBeside(const fs::path& path) {
  return fs::is_regular_file(path.parent_path() / (path.stem().string() + "-metadata.json"));
}

bool StartsWithAttachedLabel(const fs::path& path) {
  std::FILE* file = std::fopen(path.string().c_str(), "rb");
  if (!file) return false;
  std::uint8_t head[64] = {};
  const std::size_t n = std::fread(head, 1, sizeof head, file);
  std::fclose(file);
  return io::HasAttachedLabel(std::span<const std::uint8_t>(head, n));
}

const io::MissionProduct& ProductOf(const std::vector<MissionExposure>& exposures, std::size_t i) {
  return exposures[i].product;
}

// Nominal pinhole intrinsics for the rig row camera_rigs requires: the linear part of the labelled
// model (hc = A.H, vc = A.V, hs = |A x H|, vs = |A x V|), no distortion. Stages do not run on these
// (StereoFramesOnly replaces them by the labelled models' linearized pair, or drops the frames);
// the labelled model in frame_products is the camera.
PinholeIntrinsics NominalPinhole(const io::MissionProduct& product) {
  const io::LabelledCameraModel& m = product.model;
  PinholeIntrinsics k;
  k.width = product.width;
  k.height = product.height;
  k.fx = m.A.cross(m.H).norm();
  k.fy = m.A.cross(m.V).norm();
  k.cx = m.A.dot(m.H);
  k.cy = m.A.dot(m.V);
  return k;
}

std::string TraverseNameOf(const std::string& mission, const PdsIngestOptions& options) {
  return options.traverse_name.empty() ? "pds-" + Lower(mission) : options.traverse_name;
}

void InsertExposure(store::Store& store, store::FrameId frame_id, const std::string& eye, const MissionExposure& exposure) {
  const io::MissionProduct& p = exposure.product;
  auto s = store.db().Cached(
      "INSERT INTO frame_products (frame_id, eye, mission, instrument, camera, product_id, product_kind, label_path, "
      "image_path, label_bytes, sclk, sclk_s, sol, site_index, drive_index, model_type, model_json, "
      "model_reference_frame, model_reference_index, rover_frame, rover_x_m, rover_y_m, rover_z_m, rover_qw, "
      "rover_qx, rover_qy, rover_qz, rover_reference_frame, rover_reference_index, width, height, "
      "image_offset_bytes, sample_bits, start_time) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, frame_id.value).Bind(2, eye).Bind(3, p.mission).Bind(4, p.instrument).Bind(5, p.camera);
  s->Bind(6, p.product_id).Bind(7, io::ProductKindName(p.kind));
  s->Bind(8, fs::absolute(p.label_path).lexically_normal().string());
  s->Bind(9, fs::absolute(p.image_path).lexically_normal().string());
  if (exposure.label_bytes) {
    s->Bind(10, std::span<const std::uint8_t>(*exposure.label_bytes));
  } else {
    s->BindNull(10);
  }
  s->Bind(11, p.sclk).Bind(12, p.sclk_s).Bind(13, p.sol);
  auto bind_optional_int = [&](int column, const std::optional<int>& value) {
    if (value) {
      s->Bind(column, *value);
    } else {
      s->BindNull(column);
    }
  };
  auto bind_text_or_null = [&](int column, const std::string& value) {
    if (value.empty()) {
      s->BindNull(column);
    } else {
      s->Bind(column, value);
    }
  };
  bind_optional_int(14, p.site_index);
  bind_optional_int(15, p.drive_index);
  s->Bind(16, p.model.type).Bind(17, p.model.ToJson());
  bind_text_or_null(18, p.model.reference_frame);
  bind_text_or_null(19, p.model.reference_index);
  if (p.rover) {
    bind_text_or_null(20, p.rover->frame);
    s->Bind(21, p.rover->origin_offset_m.x()).Bind(22, p.rover->origin_offset_m.y()).Bind(23, p.rover->origin_offset_m.z());
    if (p.rover->rotation) {
      s->Bind(24, p.rover->rotation->w()).Bind(25, p.rover->rotation->x());
      s->Bind(26, p.rover->rotation->y()).Bind(27, p.rover->rotation->z());
    } else {
      for (int c = 24; c <= 27; ++c) s->BindNull(c);
    }
    bind_text_or_null(28, p.rover->reference_frame);
    bind_optional_int(29, p.rover->reference_index);
  } else {
    for (int c = 20; c <= 29; ++c) s->BindNull(c);
  }
  s->Bind(30, p.width).Bind(31, p.height);
  if (p.layout) {
    s->Bind(32, static_cast<std::int64_t>(p.layout->offset_bytes)).Bind(33, p.layout->sample_bits);
  } else {
    s->BindNull(32).BindNull(33);
  }
  bind_text_or_null(34, p.start_time);
  s->Run();
}

// The bytes checked in the plan: kept ones, or the file read again and checked unchanged.
std::vector<std::uint8_t> ImageBytesOf(const MissionExposure& exposure) {
  if (exposure.image_bytes) return *exposure.image_bytes;
  std::vector<std::uint8_t> bytes = ReadFileBytes(exposure.product.image_path);
  if (Sha256Hex(bytes) != exposure.image_sha256) {
    throw InputError(exposure.product.image_path.string() + ": image changed during ingest");
  }
  return bytes;
}

// The stored image's bit depth and channels, as frames records them.
void DescribeImage(const io::MissionProduct& product, store::FrameRecord& record) {
  record.width = product.width;
  record.height = product.height;
  if (product.layout) {
    record.bit_depth = product.layout->sample_bits == 8 ? 8 : 16;
    record.channels = 1;
  }
}

}  // namespace

std::optional<Rigid3d> SiteBodyFromMissionRoverPose(const io::LabelledRoverPose& pose) {
  if (!pose.rotation) return std::nullopt;
  // The mission frames meet the project's in geometry/site_frames (one place).
  MissionFrameState rover_in_site;
  rover_in_site.origin_offset_m = pose.origin_offset_m;
  rover_in_site.quaternion_s_x_y_z = JplFromQuaternion(*pose.rotation);
  return SiteBodyFromRoverFrame(rover_in_site);
}

std::vector<fs::path> FindMissionProducts(const std::vector<fs::path>& paths, std::vector<std::string>* notices) {
  std::vector<fs::path> products;
  for (const fs::path& path : paths) {
    if (!fs::exists(path)) throw InputError(path.string() + ": no such file or directory");
    if (!fs::is_directory(path)) {
      products.push_back(path);
      continue;
    }
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(path)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      if (IsLabelFile(file) || IsMetadataFile(file)) {
        products.push_back(file);
      } else if (IsXmlFile(file)) {
        // Bundle and collection labels, and XML that is no label, sit beside PDS4 products.
        if (io::IsPds4Label(file)) {
          products.push_back(file);
        } else if (notices) {
          notices->push_back(file.string() + ": skipped, not a PDS4 Product_Observational label");
        }
      } else if (HasDetachedLabel(file) || HasMetadataBeside(file)) {
        continue;  // read through its label
      } else if (StartsWithAttachedLabel(file)) {
        products.push_back(file);
      } else if (notices) {
        notices->push_back(file.string() + ": skipped, not a labelled product");
      }
    }
  }
  return products;
}

MissionIngestPlan PlanMissionIngest(const std::vector<fs::path>& paths, const PdsIngestOptions& options) {
  MissionIngestPlan plan;
  plan.paths = paths;
  plan.options = options;
  const std::vector<fs::path> files = FindMissionProducts(paths, &plan.notices);
  if (files.empty()) throw InputError("no PDS3, PDS4, VICAR or raw-image products in the paths given");

  // Pass 1: every label parsed, every image complete, every exposure placed in one frame.
  std::vector<MissionExposure>& exposures = plan.exposures;
  std::set<fs::path> images_seen;
  std::size_t kept_bytes = 0;
  {
    // No progress lines here: reading labels is quick, and a refused product leaves one line.
    for (const fs::path& file : files) {
      MissionExposure exposure;
      std::vector<std::uint8_t> bytes;
      exposure.product = io::ReadMissionProduct(file, &bytes);
      const fs::path image = fs::absolute(exposure.product.image_path).lexically_normal();
      if (!images_seen.insert(image).second) {
        plan.notices.push_back(file.string() + ": skipped, its image " + image.string() + " is already read");
        continue;
      }
      exposure.image_sha256 = Sha256Hex(bytes);
      // Small ingests keep the bytes read here instead of reading every file a second time.
      if (kept_bytes + bytes.size() <= kKeptImageBytesBudget) {
        kept_bytes += bytes.size();
        exposure.image_bytes = std::move(bytes);
      }
      if (exposure.product.label_path != exposure.product.image_path) {
        exposure.label_bytes = ReadFileBytes(exposure.product.label_path);
      }
      for (const std::string& notice : exposure.product.notices) plan.notices.push_back(notice);
      exposures.push_back(std::move(exposure));
    }
  }
  std::map<std::tuple<std::string, std::string, std::int64_t>, PlannedFrame> planned;
  for (std::size_t i = 0; i < exposures.size(); ++i) {
    const io::MissionProduct& p = exposures[i].product;
    if (!options.traverse_name.empty() && p.mission != exposures.front().product.mission) {
      throw InputError(p.label_path.string() + ": a " + p.mission + " product cannot join traverse '" +
                       options.traverse_name + "' of " + exposures.front().product.mission + " products");
    }
    const auto second = static_cast<std::int64_t>(std::floor(p.sclk_s));
    PlannedFrame& frame = planned[{p.mission, p.camera, second}];
    frame.mission = p.mission;
    frame.camera = p.camera;
    frame.sclk_second = second;
    std::optional<std::size_t>& slot = p.eye == "left" ? frame.left : p.eye == "right" ? frame.right : frame.mono;
    if (slot) {
      throw InputError(p.label_path.string() + ": a second " + p.eye + " exposure of " + p.mission + " " + p.camera +
                       " at SCLK " + std::to_string(second) + " (the first is " +
                       ProductOf(exposures, *slot).label_path.string() + ")");
    }
    slot = i;
    const io::MissionProduct& first = ProductOf(exposures, frame.First());
    if (first.width != p.width || first.height != p.height) {
      throw InputError(p.label_path.string() + ": image is " + std::to_string(p.width) + "x" +
                       std::to_string(p.height) + " but its other eye " + first.label_path.string() + " is " +
                       std::to_string(first.width) + "x" + std::to_string(first.height));
    }
  }

  for (auto& [key, frame] : planned) plan.frames.push_back(frame);
  return plan;
}

PdsIngestSummary IngestMissionProducts(store::Store& store, const std::vector<fs::path>& paths,
                                       const PdsIngestOptions& options) {
  return IngestMissionProducts(store, PlanMissionIngest(paths, options));
}

PdsIngestSummary IngestMissionProducts(store::Store& store, const MissionIngestPlan& plan) {
  const std::vector<MissionExposure>& exposures = plan.exposures;
  const PdsIngestOptions& options = plan.options;
  const std::vector<fs::path>& paths = plan.paths;
  PdsIngestSummary summary;
  summary.notices = plan.notices;
  // Pass 2: one transaction; an exception anywhere rolls all of it back.
  std::optional<Progress> progress;
  if (options.show_progress) progress.emplace("ingest products", plan.frames.size());
  store::Transaction transaction(store.db());
  std::map<std::string, store::TraverseRecord> traverses;  // by mission
  std::map<std::pair<std::string, std::string>, store::RigId> rigs;
  for (const PlannedFrame& frame : plan.frames) {
    const io::MissionProduct& first = ProductOf(exposures, frame.First());
    if (!traverses.count(frame.mission)) {
      const std::string name = TraverseNameOf(frame.mission, options);
      store::RoverId rover_id;
      if (auto rover = store.FindRover(frame.mission)) {
        rover_id = rover->id;
      } else {
        rover_id = store.InsertRover(frame.mission);
      }
      if (auto existing = store.FindTraverse(name)) {
        if (existing->rover_id != rover_id) {
          throw InputError(first.label_path.string() + ": traverse '" + name + "' is already in the store for another rover");
        }
        traverses[frame.mission] = *existing;
      } else {
        const std::string site_name = frame.mission + " site frames";
        store::SiteId site_id;
        if (auto site = store.FindSite(site_name)) {
          site_id = site->id;
        } else {
          store::SiteRecord site_record;
          site_record.name = site_name;
          site_record.body = "Mars";
          site_record.a_m = kMarsSphereRadiusM;
          site_id = store.InsertSite(site_record);
        }
        store::TraverseRecord record;
        record.name = name;
        record.site_id = site_id;
        record.rover_id = rover_id;
        record.source_dir = fs::absolute(paths.front()).lexically_normal().string();
        std::string listing;
        for (const MissionExposure& e : exposures) listing += e.image_sha256 + "\n";
        record.manifest_sha256 = Sha256Hex(std::vector<std::uint8_t>(listing.begin(), listing.end()));
        record.frames_expected = static_cast<int>(plan.frames.size());
        record.id = store.InsertTraverse(record);
        traverses[frame.mission] = record;
      }
      summary.traverses.push_back(name);
    }
    const store::TraverseRecord& traverse = traverses[frame.mission];
    const auto rig_key = std::make_pair(frame.mission, frame.camera);
    if (!rigs.count(rig_key)) {
      if (auto existing = store.FindRig(traverse.rover_id, frame.camera)) {
        if (existing->rig.left.width != first.width || existing->rig.left.height != first.height) {
          throw InputError(first.label_path.string() + ": image is " + std::to_string(first.width) + "x" +
                           std::to_string(first.height) + " but the stored rig " + frame.camera + " is " +
                           std::to_string(existing->rig.left.width) + "x" + std::to_string(existing->rig.left.height));
        }
        rigs[rig_key] = existing->id;
      } else {
        StereoRig rig;
        rig.name = frame.camera;
        rig.left = NominalPinhole(frame.left ? ProductOf(exposures, *frame.left) : first);
        rig.right = NominalPinhole(frame.right ? ProductOf(exposures, *frame.right) : first);
        rigs[rig_key] = store.InsertRig(traverse.rover_id, rig);
      }
    }
    const store::RigId rig_id = rigs[rig_key];
    const double timestamp_s = first.sclk_s;
    // A frame ingested before must be the same exposures; then it is skipped.
    const MissionExposure& primary = exposures[frame.First()];
    const MissionExposure* secondary = frame.Stereo() ? &exposures[*frame.right] : nullptr;
    if (auto stored_id = store.FindFrame(traverse.id, rig_id, timestamp_s)) {
      const store::FrameInfo stored = [&] {
        for (const store::FrameInfo& info : store.ListFrames(traverse.id, rig_id)) {
          if (info.id == *stored_id) return info;
        }
        throw NotFoundError("frame " + std::to_string(stored_id->value));
      }();
      if (stored.left_sha256 != primary.image_sha256 || stored.right_sha256 != (secondary ? secondary->image_sha256 : "")) {
        throw InputError(first.label_path.string() + ": frame of " + frame.camera + " at SCLK " + first.sclk +
                         " is already stored with different images");
      }
      ++summary.frames_already_stored;
      if (progress) progress->Advance();
      continue;
    }
    store::FrameRecord record;
    record.traverse_id = traverse.id;
    record.rig_id = rig_id;
    record.sol = first.sol;
    record.timestamp_s = timestamp_s;
    record.left_path = fs::absolute(primary.product.image_path).lexically_normal().string();
    record.left_image = ImageBytesOf(primary);
    record.left_sha256 = primary.image_sha256;
    if (secondary) {
      record.right_path = fs::absolute(secondary->product.image_path).lexically_normal().string();
      record.right_image = ImageBytesOf(*secondary);
      record.right_sha256 = secondary->image_sha256;
    }
    DescribeImage(first, record);
    // The prior is the left (or only) exposure's labelled rover pose.
    if (first.rover) record.T_site_body_prior = SiteBodyFromMissionRoverPose(*first.rover);
    const store::FrameId frame_id = store.InsertFrame(record);
    if (frame.Stereo()) {
      InsertExposure(store, frame_id, "left", primary);
      InsertExposure(store, frame_id, "right", *secondary);
      ++summary.stereo_frames_added;
    } else {
      // A single left or right exposure keeps its eye; the frame is mono either way.
      InsertExposure(store, frame_id, first.eye, primary);
      ++summary.mono_frames_added;
    }
    for (const std::optional<std::size_t>& i : {frame.left, frame.right, frame.mono}) {
      if (!i) continue;
      const io::MissionProduct& p = ProductOf(exposures, *i);
      ++summary.products_per_model_type[p.model.type];
      ++summary.products_per_instrument[p.mission + " " + p.instrument];
      ++summary.products;
    }
    if (progress) progress->Advance();
  }
  // A traverse grows with each ingest of its mission's products: it expects what it holds.
  for (const auto& [mission, traverse] : traverses) {
    auto update = store.db().Cached(
        "UPDATE traverses SET frames_expected = (SELECT count(*) FROM frames WHERE traverse_id = ?1) "
        "WHERE traverse_id = ?1");
    update->Bind(1, traverse.id.value).Run();
  }
  transaction.Commit();
  return summary;
}

std::vector<store::FrameInfo> StereoFramesOnly(store::Store& store, std::vector<store::FrameInfo> frames,
                                               const std::string& stage, StereoRig* rig) {
  auto models = store.db().Cached(
      "SELECT eye, model_type, model_json, coalesce(model_reference_frame, ''), width, height FROM frame_products "
      "WHERE frame_id = ? ORDER BY eye");
  int mono = 0;
  std::vector<store::FrameInfo> stereo, products;
  // The one (left, right) pair of labelled models all product frames share, if they do.
  std::optional<std::pair<nlohmann::json, nlohmann::json>> shared;
  std::string shared_frame;
  bool one_pair = true;
  for (store::FrameInfo& frame : frames) {
    if (frame.right_sha256.empty()) {
      ++mono;
      continue;
    }
    models->Bind(1, frame.id.value);
    std::map<std::string, nlohmann::json> by_eye;
    std::string reference_frame;
    while (models->Step()) {
      nlohmann::json j = nlohmann::json::parse(models->Text(2));
      j["model"] = models->Text(1);
      j["width"] = models->Int(4);
      j["height"] = models->Int(5);
      by_eye[models->Text(0)] = std::move(j);
      reference_frame = models->Text(3);
    }
    models->Reset();
    if (by_eye.empty()) {
      stereo.push_back(std::move(frame));
      continue;
    }
    if (!by_eye.count("left") || !by_eye.count("right")) {
      one_pair = false;
    } else if (!shared) {
      shared.emplace(by_eye["left"], by_eye["right"]);
      shared_frame = reference_frame;
    } else if (shared->first != by_eye["left"] || shared->second != by_eye["right"] ||
               shared_frame != reference_frame) {
      one_pair = false;
    }
    products.push_back(std::move(frame));
  }
  std::string why_products_dropped;
  if (!products.empty()) {
    if (!one_pair) {
      why_products_dropped = "their camera models differ between frames";
    } else if (shared_frame.rfind("ROVER", 0) != 0) {
      why_products_dropped = "their models are labelled in " + (shared_frame.empty() ? "no frame" : shared_frame) +
                             ", not a rover frame";
    } else {
      try {
        // Labelled in the mission's rover frame (x forward, y right, z down): into the body frame.
        const CahvModel left = TransformCahvModel(CahvModelFromJson(shared->first), T_body_rover());
        const CahvModel right = TransformCahvModel(CahvModelFromJson(shared->second), T_body_rover());
        *rig = CahvStereoRig(rig->name, left, right);
      } catch (const InputError& e) {
        why_products_dropped = std::string("their camera models do not linearize (") + e.what() + ")";
      }
    }
    if (why_products_dropped.empty()) {
      // Product frames of one rig are the only frames it has (a rig per instrument pair).
      stereo.insert(stereo.end(), std::make_move_iterator(products.begin()), std::make_move_iterator(products.end()));
      std::sort(stereo.begin(), stereo.end(),
                [](const store::FrameInfo& a, const store::FrameInfo& b) { return a.timestamp_s < b.timestamp_s; });
    }
  }
  if (mono > 0 || !why_products_dropped.empty()) {
    std::string notice = stage + ": rig " + rig->name + ": skipped " + std::to_string(mono) + " mono frame(s)";
    if (!why_products_dropped.empty()) {
      notice += " and " + std::to_string(products.size()) + " stereo product frame(s): " + why_products_dropped;
    }
    std::fprintf(stderr, "%s; %zu stereo frame(s) left\n", notice.c_str(), stereo.size());
  } else if (!products.empty()) {
    std::fprintf(stderr, "%s: rig %s: %zu product frame(s) on their %s pair, linearized and rectified\n",
                 stage.c_str(), rig->name.c_str(), products.size(), ToString(rig->left_model->type).c_str());
  }
  return stereo;
}

}  // namespace rovernav::pipeline
