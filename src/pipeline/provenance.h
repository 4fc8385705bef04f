#pragma once
// Provenance of the stage runs (issue 26): every run that stores results records its resolved
// configuration (JSON, the keys of docs/config.md), the configuration's SHA-256, the rovernav
// version and the git commit (schema/0016_stage_runs.sql). Resuming stored results under another
// configuration is refused, naming the first key that differs; --restart recomputes.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "store/store.h"

namespace rovernav::pipeline {

// What a run's results belong to: the stage, and its traverse and rig, or tile (or both).
struct StageTarget {
  std::string stage;        // vo, map, hazard, roi_orbital, roi_rover, localize
  std::string description;  // "vo of traverse 't', rig 'locam'", for messages
  std::optional<std::int64_t> traverse_id, rig_id, tile_id;
};

// The canonical text of a configuration (sorted keys, no white space) and its SHA-256.
std::string ConfigText(const nlohmann::json& config);
std::string ConfigSha256(const nlohmann::json& config);

// InputError "STORE: <target> was stored under another configuration (first differing key: K,
// stored X, now Y); ..." when the target has stored results (has_results) and its latest
// recorded run used another configuration. Results stored before provenance (no run recorded)
// are not checked.
void RefuseOtherConfiguration(store::Store& store, const StageTarget& target, const nlohmann::json& config,
                              bool has_results);

// The run's row; call inside the transaction that stores its first results.
std::int64_t RecordStageRun(store::Store& store, const StageTarget& target, const nlohmann::json& config, bool restart);

// `rovernav info`'s lines: each stage's runs with their target, configuration hash and build.
std::string FormatStageRuns(store::Store& store);

}  // namespace rovernav::pipeline
