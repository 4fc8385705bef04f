#include "pipeline/provenance.h"

#include <cstdio>
#include <map>
#include <span>

#include "core/build_info.h"
#include "core/config_json.h"
#include "core/error.h"
#include "core/sha256.h"
#include "core/version.h"
#include "store/stage_run_table.h"

namespace rovernav::pipeline {
namespace {

// The value at a dotted key, as JSON text ("absent" when the key is missing).
std::string ValueAt(const nlohmann::json& config, const std::string& key) {
  const nlohmann::json* node = &config;
  std::size_t start = 0;
  while (start <= key.size()) {
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(part)) return "absent";
    node = &node->at(part);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  std::string text = node->dump();
  return text.size() > 40 ? text.substr(0, 37) + "..." : text;
}

}  // namespace

std::string ConfigText(const nlohmann::json& config) { return config.dump(); }

std::string ConfigSha256(const nlohmann::json& config) {
  const std::string text = ConfigText(config);
  return Sha256Hex(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

void RefuseOtherConfiguration(store::Store& store, const StageTarget& target, const nlohmann::json& config,
                              bool has_results) {
  if (!has_results) return;
  const auto last = store::LatestStageRun(store, target.stage, target.traverse_id, target.rig_id, target.tile_id);
  if (!last || last->config_sha256 == ConfigSha256(config)) return;
  nlohmann::json stored;
  try {
    stored = nlohmann::json::parse(last->config_json);
  } catch (const nlohmann::json::exception&) {
    throw StoreError(store.db().path() + ": stage run " + std::to_string(last->run_id) + " has a configuration that is not JSON");
  }
  const std::string key = config::FirstDifference(stored, config);
  throw InputError(store.db().path() + ": " + target.description + " was stored under another configuration (run " +
                   std::to_string(last->run_id) + "; first differing key: " + key + ", stored " + ValueAt(stored, key) +
                   ", now " + ValueAt(config, key) + "); give the same configuration to resume, or --restart");
}

std::int64_t RecordStageRun(store::Store& store, const StageTarget& target, const nlohmann::json& config, bool restart) {
  store::StageRunRecord run;
  run.stage = target.stage;
  run.traverse_id = target.traverse_id;
  run.rig_id = target.rig_id;
  run.tile_id = target.tile_id;
  run.config_json = ConfigText(config);
  run.config_sha256 = ConfigSha256(config);
  run.restart = restart;
  run.rovernav_version = kVersion;
  run.git_commit = GitCommit();
  return store::InsertStageRun(store, run);
}

std::string FormatStageRuns(store::Store& store) {
  const std::vector<store::StageRunRecord> runs = store::ListStageRuns(store);
  std::map<std::int64_t, std::string> traverses, rigs, tiles;
  for (const store::TraverseRecord& t : store.ListTraverses()) {
    traverses[t.id.value] = t.name;
    for (const store::RigRecord& rig : store.ListRigs(t.rover_id)) rigs[rig.id.value] = rig.rig.name;
  }
  std::string out = "stage runs: " + std::to_string(runs.size()) + "\n";
  for (const char* stage : {"vo", "map", "hazard", "roi_orbital", "roi_rover", "localize"}) {
    for (const store::StageRunRecord& r : runs) {
      if (r.stage != stage) continue;
      std::string target;
      if (r.traverse_id) target += " traverse " + traverses[*r.traverse_id];
      if (r.rig_id) target += " rig " + rigs[*r.rig_id];
      if (r.tile_id) target += " tile " + std::to_string(*r.tile_id);
      char line[512];
      std::snprintf(line, sizeof line, "  %s run %lld:%s, config %s%s, rovernav %s (%s), %s\n", stage,
                    static_cast<long long>(r.run_id), target.c_str(), r.config_sha256.substr(0, 12).c_str(),
                    r.restart ? " (restart)" : "", r.rovernav_version.c_str(), r.git_commit.c_str(), r.created_at.c_str());
      out += line;
    }
  }
  return out;
}

}  // namespace rovernav::pipeline
