#pragma once
// Ingest: traverse downlinks and orbital rasters into the store. Everything is checked before
// anything is written, so bad input leaves the store as it was; frames are then committed in
// batches, so a killed ingest keeps what it committed and a re-run completes it.
#include <filesystem>
#include <optional>
#include <string>

#include "io/traverse_manifest.h"
#include "pipeline/sol_range.h"
#include "store/store.h"

namespace rovernav::pipeline {

struct IngestOptions {
  int batch_frames = 32;  // frames per transaction
  bool show_progress = true;
  std::optional<SolRange> sol;  // only the manifest's frames on these sols (rovernav batch)

  std::string Validate() const;
};

struct IngestSummary {
  std::string traverse_name;
  store::TraverseId traverse_id;
  int frames_in_manifest = 0;
  int frames_added = 0;
  int frames_already_stored = 0;
  bool traverse_was_new = false;
};

IngestSummary IngestTraverse(store::Store& store, const std::filesystem::path& traverse_dir,
                             const IngestOptions& options = {});
// The same for a manifest built in memory (importers); image paths are relative to manifest.directory.
IngestSummary IngestManifest(store::Store& store, const io::TraverseManifest& manifest,
                             const IngestOptions& options = {});

struct OrbitalIngestSummary {
  store::TileId image_tile_id;
  std::optional<store::TileId> dem_tile_id;
  bool image_already_stored = false;
  bool dem_already_stored = false;
};

OrbitalIngestSummary IngestOrbital(store::Store& store, const std::string& image_path,
                                   const std::optional<std::string>& dem_path);

}  // namespace rovernav::pipeline
