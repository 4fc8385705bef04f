#pragma once
// `rovernav ingest --format pds`: mission products (PDS3, PDS4, VICAR, raw-image JSON) into the store.
// Every product is read and checked before anything is written, and everything is written in one
// transaction, so bad input leaves the store as it was. Left and right exposures of one
// instrument and SCLK second become one stereo frame; a single exposure becomes a mono frame
// (an empty right image). Per exposure, frame_products keeps the label's values as labelled.
#include <filesystem>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geometry/transform.h"
#include "io/pds_product.h"
#include "store/store.h"

namespace rovernav::pipeline {

struct PdsIngestOptions {
  std::string traverse_name;  // empty: one traverse per mission, "pds-" + the mission in lower case
  bool show_progress = true;
};

struct PdsIngestSummary {
  int products = 0;
  int stereo_frames_added = 0;
  int mono_frames_added = 0;
  int frames_already_stored = 0;
  std::map<std::string, int> products_per_model_type;  // "CAHVOR" -> 5
  std::map<std::string, int> products_per_instrument;  // "MSL NAV_LEFT_B" -> 4
  std::vector<std::string> traverses;
  std::vector<std::string> notices;  // files in directories that are not products, extra bands
};

// The product files named by `paths` (files, or directories searched recursively). Files in a
// directory that are no product (licences, crops, an image without metadata) become notices; a
// file named explicitly must be a product.
std::vector<std::filesystem::path> FindMissionProducts(const std::vector<std::filesystem::path>& paths,
                                                       std::vector<std::string>* notices);

struct MissionExposure {
  io::MissionProduct product;
  std::string image_sha256;
  std::optional<std::vector<std::uint8_t>> label_bytes;  // a detached label or raw JSON, as it came
  std::optional<std::vector<std::uint8_t>> image_bytes;  // kept from the check while under a budget
};

struct PlannedFrame {
  std::string mission, camera;
  std::int64_t sclk_second = 0;
  std::optional<std::size_t> left, right, mono;  // indices into MissionIngestPlan::exposures
  std::size_t First() const { return left ? *left : mono ? *mono : *right; }
  bool Stereo() const { return left && right; }
};

// Everything read and checked, nothing written: the store is opened only once this succeeded.
struct MissionIngestPlan {
  std::vector<std::filesystem::path> paths;
  PdsIngestOptions options;
  std::vector<MissionExposure> exposures;
  std::vector<PlannedFrame> frames;  // ordered by mission, camera and SCLK
  std::vector<std::string> notices;
};

MissionIngestPlan PlanMissionIngest(const std::vector<std::filesystem::path>& paths,
                                    const PdsIngestOptions& options = {});
PdsIngestSummary IngestMissionProducts(store::Store& store, const MissionIngestPlan& plan);
PdsIngestSummary IngestMissionProducts(store::Store& store, const std::vector<std::filesystem::path>& paths,
                                       const PdsIngestOptions& options = {});

// The labelled rover pose (mission site frame x north, y east, z down; rover frame x forward,
// y right, z down) as rovernav's T_site_body (site ENU, body x forward, y left, z up). The one
// place this conversion is made for ingest; nullopt without a labelled rotation.
std::optional<Rigid3d> SiteBodyFromMissionRoverPose(const io::LabelledRoverPose& pose);

// The frames a stereo stage runs on, and the rig it runs them with. Mono frames are dropped.
// Product frames run when the rig's stereo ones all carry one left and one right model, labelled
// in a rover frame (a body-fixed Hazcam, or a mast held still over a drive): *rig becomes their
// CahvStereoRig in the body frame (cahv_rectify.h), whose StereoRectifier the stage warps each
// pair with. Otherwise, or when the pair does not linearize, they are dropped. What is dropped is
// said in one notice line on stderr naming the stage and the rig.
std::vector<store::FrameInfo> StereoFramesOnly(store::Store& store, std::vector<store::FrameInfo> frames,
                                               const std::string& stage, StereoRig* rig);

}  // namespace rovernav::pipeline
