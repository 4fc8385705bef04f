#include "pipeline/ingest.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>

#include <opencv2/core/utility.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "core/sha256.h"
#include "io/image_decode.h"
#include "io/raster.h"
#include "io/traverse_manifest.h"
#include "pipeline/profiles.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

struct CheckedImage {
  std::string sha256;
  io::DecodedImage decoded;
};

// What pass 1 learnt of a frame's pair: what pass 3 stores without decoding again.
struct CheckedPair {
  std::string left_sha256, right_sha256;
  int width = 0, height = 0, bit_depth = 8, channels = 1;  // the left image's
};

CheckedImage ReadAndCheckImage(const fs::path& path, const std::string& role) {
  if (!fs::exists(path)) throw InputError(path.string() + ": missing " + role + " image");
  const std::vector<std::uint8_t> bytes = ReadFileBytes(path);
  CheckedImage image;
  image.decoded = io::DecodeImage(bytes, path.string());
  image.sha256 = Sha256Hex(bytes);
  return image;
}

void CheckSize(const io::DecodedImage& image, const PinholeIntrinsics& calibration, const fs::path& path,
               const std::string& rig, const std::string& side) {
  if (image.width != calibration.width || image.height != calibration.height) {
    throw InputError(path.string() + ": image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                     " but rig '" + rig + "' " + side + " calibration is " + std::to_string(calibration.width) + "x" +
                     std::to_string(calibration.height));
  }
}

bool SameIntrinsics(const PinholeIntrinsics& a, const PinholeIntrinsics& b) {
  auto close = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(x)); };
  if (a.width != b.width || a.height != b.height) return false;
  if (!close(a.fx, b.fx) || !close(a.fy, b.fy) || !close(a.cx, b.cx) || !close(a.cy, b.cy)) return false;
  for (int i = 0; i < 5; ++i) {
    if (!close(a.distortion[i], b.distortion[i])) return false;
  }
  return true;
}

bool SamePose(const Rigid3d& a, const Rigid3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < 1e-9;
}

bool SameModel(const std::optional<CahvModel>& a, const std::optional<CahvModel>& b) {
  if (!a || !b) return !a && !b;
  return CahvModelToJson(*a) == CahvModelToJson(*b);  // doubles as written: 17 digits round-trip
}

bool SameRig(const StereoRig& a, const StereoRig& b) {
  return SameIntrinsics(a.left, b.left) && SameIntrinsics(a.right, b.right) && SamePose(a.T_right_left, b.T_right_left) &&
         SamePose(a.T_body_left, b.T_body_left) && SameModel(a.left_model, b.left_model) &&
         SameModel(a.right_model, b.right_model);
}

// The stored site, or a new one; InputError when a site of that name differs.
store::SiteId ResolveSite(store::Store& store, const io::TraverseManifest& manifest) {
  const io::ManifestSite& site = manifest.site;
  if (auto existing = store.FindSite(site.name)) {
    const bool same = existing->body == site.body && existing->a_m == site.a_m && existing->inv_f == site.inv_f &&
                      existing->origin_lat_deg == site.origin_lat_deg && existing->origin_lon_deg == site.origin_lon_deg &&
                      existing->origin_height_m == site.origin_height_m;
    if (!same) {
      throw InputError(manifest.manifest_path.string() + ": site '" + site.name +
                       "' is already in the store with a different body or origin");
    }
    return existing->id;
  }
  store::SiteRecord record;
  record.name = site.name;
  record.body = site.body;
  record.a_m = site.a_m;
  record.inv_f = site.inv_f;
  record.origin_lat_deg = site.origin_lat_deg;
  record.origin_lon_deg = site.origin_lon_deg;
  record.origin_height_m = site.origin_height_m;
  return store.InsertSite(record);
}

}  // namespace

std::string IngestOptions::Validate() const {
  if (batch_frames < 1) return "batch_frames must be at least 1";
  return {};
}

IngestSummary IngestTraverse(store::Store& store, const fs::path& traverse_dir, const IngestOptions& options) {
  return IngestManifest(store, io::ReadTraverseManifest(traverse_dir), options);
}

IngestSummary IngestManifest(store::Store& store, const io::TraverseManifest& whole, const IngestOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty()) throw InputError(problem);
  // --sol: the frames of those sols only (a downlink a sol at a time, or a rovernav batch task);
  // the traverse's header rows are those of the whole manifest.
  io::TraverseManifest selected;
  if (options.sol) {
    selected = whole;
    std::erase_if(selected.frames, [&](const io::ManifestFrame& f) { return !options.sol->Contains(f.sol); });
    if (selected.frames.empty())
      throw InputError(whole.manifest_path.string() + ": no frames on " + options.sol->Describe());
  }
  const io::TraverseManifest& manifest = options.sol ? selected : whole;
  const fs::path& traverse_dir = manifest.directory;
  IngestSummary summary;
  summary.traverse_name = manifest.name;
  summary.frames_in_manifest = static_cast<int>(manifest.frames.size());

  // The sensor profiles the rigs name, as shipped (checked before anything is written).
  std::map<std::string, std::string> profile_texts;  // by rig name
  for (std::size_t i = 0; i < manifest.rigs.size(); ++i) {
    const auto named = manifest.rig_profiles.find(manifest.rigs[i].name);
    if (named == manifest.rig_profiles.end()) continue;
    const std::string where = manifest.manifest_path.string() + ": rigs[" + std::to_string(i) + "].profile";
    profile_texts[named->first] = ShippedProfile(named->second, where).dump();
  }

  // Pass 1: every image readable, complete, left/right of the same size and of the calibrated size.
  // Frames are checked in parallel, a chunk at a time; the error reported is the first frame's.
  std::vector<CheckedPair> checked(manifest.frames.size());
  {
    auto check = [&](std::size_t i) {
      const io::ManifestFrame& frame = manifest.frames[i];
      const StereoRig& rig = *manifest.FindRig(frame.rig);
      const fs::path left_path = traverse_dir / frame.left_path;
      const fs::path right_path = traverse_dir / frame.right_path;
      const CheckedImage left = ReadAndCheckImage(left_path, "left");
      const CheckedImage right = ReadAndCheckImage(right_path, "right");
      if (left.decoded.width != right.decoded.width || left.decoded.height != right.decoded.height) {
        throw InputError(right_path.string() + ": right image is " + std::to_string(right.decoded.width) + "x" +
                         std::to_string(right.decoded.height) + " but its left image " + left_path.string() + " is " +
                         std::to_string(left.decoded.width) + "x" + std::to_string(left.decoded.height));
      }
      CheckSize(left.decoded, rig.left, left_path, rig.name, "left");
      CheckSize(right.decoded, rig.right, right_path, rig.name, "right");
      checked[i] = {left.sha256, right.sha256, left.decoded.width, left.decoded.height, left.decoded.bit_depth,
                    left.decoded.channels};
    };
    std::optional<Progress> progress;
    if (options.show_progress) progress.emplace("check images", manifest.frames.size());
    constexpr std::size_t kChunkFrames = 32;
    for (std::size_t first = 0; first < manifest.frames.size(); first += kChunkFrames) {
      const std::size_t count = std::min(kChunkFrames, manifest.frames.size() - first);
      std::vector<std::exception_ptr> errors(count);
      cv::parallel_for_(cv::Range(0, static_cast<int>(count)), [&](const cv::Range& range) {
        for (int k = range.start; k < range.end; ++k) {
          try {
            check(first + static_cast<std::size_t>(k));
          } catch (...) {
            errors[static_cast<std::size_t>(k)] = std::current_exception();
          }
        }
      });
      for (const std::exception_ptr& error : errors)
        if (error) std::rethrow_exception(error);
      if (progress) progress->Advance(count);
    }
  }

  // Pass 2: consistency with what the store already holds, and the traverse's header rows.
  std::map<std::string, store::RigId> rig_ids;
  {
    store::Transaction transaction(store.db());
    const store::SiteId site_id = ResolveSite(store, manifest);
    store::RoverId rover_id;
    if (auto rover = store.FindRover(manifest.rover_name)) {
      rover_id = rover->id;
    } else {
      rover_id = store.InsertRover(manifest.rover_name);
    }
    for (const StereoRig& rig : manifest.rigs) {
      const auto named = manifest.rig_profiles.find(rig.name);
      const std::string profile = named == manifest.rig_profiles.end() ? "" : named->second;
      if (auto existing = store.FindRig(rover_id, rig.name)) {
        if (!SameRig(existing->rig, rig)) {
          throw InputError(manifest.manifest_path.string() + ": rig '" + rig.name + "' of rover '" + manifest.rover_name +
                           "' is already in the store with a different calibration");
        }
        if (existing->profile != profile) {
          throw InputError(manifest.manifest_path.string() + ": rig '" + rig.name + "' of rover '" + manifest.rover_name +
                           "' is already in the store with profile '" + existing->profile + "', not '" + profile + "'");
        }
        rig_ids[rig.name] = existing->id;
      } else {
        rig_ids[rig.name] = store.InsertRig(rover_id, rig, profile, profile.empty() ? "" : profile_texts.at(rig.name));
      }
    }
    if (auto existing = store.FindTraverse(manifest.name)) {
      if (existing->site_id != site_id || existing->rover_id != rover_id) {
        throw InputError(manifest.manifest_path.string() + ": traverse '" + manifest.name +
                         "' is already in the store with another site or rover");
      }
      summary.traverse_id = existing->id;
    } else {
      store::TraverseRecord record;
      record.name = manifest.name;
      record.site_id = site_id;
      record.rover_id = rover_id;
      record.source_dir = fs::absolute(traverse_dir).lexically_normal().string();
      record.manifest_sha256 = manifest.manifest_sha256;
      record.frames_expected = static_cast<int>(whole.frames.size());
      record.primary_rig = manifest.primary_rig.empty() ? manifest.rigs.front().name : manifest.primary_rig;
      summary.traverse_id = store.InsertTraverse(record);
      summary.traverse_was_new = true;
    }
    // A stored frame at the same rig and time must be the same images.
    for (std::size_t i = 0; i < manifest.frames.size(); ++i) {
      const io::ManifestFrame& frame = manifest.frames[i];
      if (auto frame_id = store.FindFrame(summary.traverse_id, rig_ids[frame.rig], frame.timestamp_s)) {
        const store::FrameRecord stored = store.GetFrame(*frame_id);
        if (stored.left_sha256 != checked[i].left_sha256 || stored.right_sha256 != checked[i].right_sha256) {
          throw InputError((traverse_dir / frame.left_path).string() + ": frame at timestamp_s " +
                           std::to_string(frame.timestamp_s) + " of rig '" + frame.rig +
                           "' is already stored with different images");
        }
      }
    }
    transaction.Commit();
  }

  // Pass 3: the frames, in batches; frames already stored are skipped. A batch's files are read
  // and hashed in parallel before its write transaction, so that writers side by side on a
  // PostgreSQL store (rovernav batch) read while another writes; the transaction checks again
  // which frames are stored.
  std::optional<Progress> progress;
  if (options.show_progress) progress.emplace("ingest frames", manifest.frames.size());
  std::size_t next = 0;
  while (next < manifest.frames.size()) {
    const std::size_t batch_start = next;
    const std::size_t end = std::min(manifest.frames.size(), next + static_cast<std::size_t>(options.batch_frames));
    std::vector<std::size_t> todo;
    for (std::size_t i = batch_start; i < end; ++i) {
      const io::ManifestFrame& frame = manifest.frames[i];
      if (!store.FindFrame(summary.traverse_id, rig_ids[frame.rig], frame.timestamp_s)) todo.push_back(i);
    }
    std::vector<store::FrameRecord> records(todo.size());
    std::vector<std::exception_ptr> errors(todo.size());
    cv::parallel_for_(cv::Range(0, static_cast<int>(todo.size())), [&](const cv::Range& range) {
      for (int k = range.start; k < range.end; ++k) {
        const std::size_t i = todo[static_cast<std::size_t>(k)];
        const io::ManifestFrame& frame = manifest.frames[i];
        store::FrameRecord& record = records[static_cast<std::size_t>(k)];
        try {
          record.left_image = ReadFileBytes(traverse_dir / frame.left_path);
          record.right_image = ReadFileBytes(traverse_dir / frame.right_path);
          // The files must not have changed since pass 1.
          record.left_sha256 = Sha256Hex(record.left_image);
          record.right_sha256 = Sha256Hex(record.right_image);
          if (record.left_sha256 != checked[i].left_sha256 || record.right_sha256 != checked[i].right_sha256) {
            throw InputError((traverse_dir / frame.left_path).string() + ": image changed during ingest");
          }
        } catch (...) {
          errors[static_cast<std::size_t>(k)] = std::current_exception();
        }
      }
    });
    for (const std::exception_ptr& error : errors)
      if (error) std::rethrow_exception(error);
    store::Transaction transaction(store.db());
    summary.frames_already_stored += static_cast<int>(end - batch_start - todo.size());
    for (std::size_t k = 0; k < todo.size(); ++k) {
      const std::size_t i = todo[k];
      const io::ManifestFrame& frame = manifest.frames[i];
      const store::RigId rig_id = rig_ids[frame.rig];
      if (store.FindFrame(summary.traverse_id, rig_id, frame.timestamp_s)) {  // another writer's, meanwhile
        ++summary.frames_already_stored;
        continue;
      }
      store::FrameRecord& record = records[k];
      record.traverse_id = summary.traverse_id;
      record.rig_id = rig_id;
      record.sol = frame.sol;
      record.timestamp_s = frame.timestamp_s;
      record.left_path = frame.left_path;
      record.right_path = frame.right_path;
      // The same bytes as in pass 1 (same SHA-256), so the header pass 1 decoded.
      record.width = checked[i].width;
      record.height = checked[i].height;
      record.bit_depth = checked[i].bit_depth;
      record.channels = checked[i].channels;
      record.T_site_body_prior = frame.T_site_body_prior;
      record.T_site_body_truth = frame.T_site_body_truth;
      store.InsertFrame(record);
      ++summary.frames_added;
    }
    transaction.Commit();
    next = end;
    if (progress) progress->Advance(end - batch_start);
  }
  return summary;
}

OrbitalIngestSummary IngestOrbital(store::Store& store, const std::string& image_path,
                                   const std::optional<std::string>& dem_path) {
  // Check both rasters, to their last pixel, before writing anything: a truncated file's header
  // reads fine and would fail only at `roi`.
  const io::RasterInfo image = io::ReadRasterInfo(image_path);
  io::CheckRasterPixels(image_path);
  std::optional<io::RasterInfo> dem;
  if (dem_path) {
    dem = io::ReadRasterInfo(*dem_path);
    io::CheckRasterPixels(*dem_path);
    if (!io::RastersOverlap(image, *dem)) {
      throw InputError(*dem_path + ": DEM does not overlap its image " + image_path);
    }
  }
  auto make_record = [](const io::RasterInfo& info, const std::string& kind) {
    store::TileRecord record;
    record.kind = kind;
    record.path = fs::absolute(info.path).lexically_normal().string();
    record.sha256 = Sha256HexOfFile(info.path);
    record.driver = info.driver;
    record.crs_wkt = info.crs_wkt;
    record.geotransform.assign(info.geotransform.begin(), info.geotransform.end());
    record.width = info.width;
    record.height = info.height;
    record.band_count = info.band_count;
    record.pixel_scale_m = info.pixel_scale_m;
    record.sun_azimuth_deg = info.sun_azimuth_deg;
    record.sun_elevation_deg = info.sun_elevation_deg;
    return record;
  };
  OrbitalIngestSummary summary;
  store::Transaction transaction(store.db());
  if (dem) {
    const store::TileRecord record = make_record(*dem, "dem");
    if (auto existing = store.FindTileBySha256(record.sha256)) {
      summary.dem_tile_id = existing->id;
      summary.dem_already_stored = true;
    } else {
      summary.dem_tile_id = store.InsertTile(record);
    }
  }
  store::TileRecord record = make_record(image, "image");
  record.dem_tile_id = summary.dem_tile_id;
  if (auto existing = store.FindTileBySha256(record.sha256)) {
    summary.image_tile_id = existing->id;
    summary.image_already_stored = true;
  } else {
    summary.image_tile_id = store.InsertTile(record);
  }
  transaction.Commit();
  return summary;
}

}  // namespace rovernav::pipeline
