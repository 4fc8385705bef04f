#pragma once
// Rows of stage_runs (schema/0016_stage_runs.sql): each stage run's resolved configuration and
// the build that ran it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/records.h"
#include "store/store.h"

namespace rovernav::store {

struct StageRunRecord {
  std::int64_t run_id = 0;
  std::string stage;  // vo, map, hazard, roi_orbital, roi_rover, localize
  std::optional<std::int64_t> traverse_id, rig_id, tile_id;
  std::string config_json, config_sha256;
  bool restart = false;
  std::string rovernav_version, git_commit, created_at;
};

std::int64_t InsertStageRun(Store& store, const StageRunRecord& run);
// The latest run of the stage on this target (the same traverse, rig and tile, NULLs alike).
std::optional<StageRunRecord> LatestStageRun(Store& store, const std::string& stage, std::optional<std::int64_t> traverse_id,
                                             std::optional<std::int64_t> rig_id, std::optional<std::int64_t> tile_id);
// Every run, oldest first.
std::vector<StageRunRecord> ListStageRuns(Store& store);

}  // namespace rovernav::store
