#include "store/stage_run_table.h"

namespace rovernav::store {
namespace {

void BindOptional(Statement& s, int index, const std::optional<std::int64_t>& value) {
  if (value) {
    s.Bind(index, *value);
  } else {
    s.BindNull(index);
  }
}

std::optional<std::int64_t> OptionalInt(const Statement& s, int column) {
  if (s.IsNull(column)) return std::nullopt;
  return s.Int(column);
}

constexpr const char* kColumns =
    "run_id, stage, traverse_id, rig_id, tile_id, config_json, config_sha256, restart, rovernav_version, git_commit, "
    "created_at";

StageRunRecord ReadRun(const Statement& s) {
  StageRunRecord r;
  r.run_id = s.Int(0);
  r.stage = s.Text(1);
  r.traverse_id = OptionalInt(s, 2);
  r.rig_id = OptionalInt(s, 3);
  r.tile_id = OptionalInt(s, 4);
  r.config_json = s.Text(5);
  r.config_sha256 = s.Text(6);
  r.restart = s.Int(7) != 0;
  r.rovernav_version = s.Text(8);
  r.git_commit = s.Text(9);
  r.created_at = s.Text(10);
  return r;
}

}  // namespace

std::int64_t InsertStageRun(Store& store, const StageRunRecord& r) {
  auto s = store.db().Cached(
      "INSERT INTO stage_runs (stage, traverse_id, rig_id, tile_id, config_json, config_sha256, restart, "
      "rovernav_version, git_commit) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, r.stage);
  BindOptional(*s, 2, r.traverse_id);
  BindOptional(*s, 3, r.rig_id);
  BindOptional(*s, 4, r.tile_id);
  s->Bind(5, r.config_json).Bind(6, r.config_sha256).Bind(7, r.restart ? 1 : 0);
  s->Bind(8, r.rovernav_version).Bind(9, r.git_commit);
  s->Run();
  return store.db().LastInsertRowId();
}

std::optional<StageRunRecord> LatestStageRun(Store& store, const std::string& stage, std::optional<std::int64_t> traverse_id,
                                             std::optional<std::int64_t> rig_id, std::optional<std::int64_t> tile_id) {
  auto s = store.db().Cached(std::string("SELECT ") + kColumns +
                             " FROM stage_runs WHERE stage = ? AND traverse_id IS NOT DISTINCT FROM ? "
                             "AND rig_id IS NOT DISTINCT FROM ? AND tile_id IS NOT DISTINCT FROM ? "
                             "ORDER BY run_id DESC LIMIT 1");
  s->Bind(1, stage);
  BindOptional(*s, 2, traverse_id);
  BindOptional(*s, 3, rig_id);
  BindOptional(*s, 4, tile_id);
  if (!s->Step()) return std::nullopt;
  return ReadRun(*s);
}

std::vector<StageRunRecord> ListStageRuns(Store& store) {
  auto s = store.db().Cached(std::string("SELECT ") + kColumns + " FROM stage_runs ORDER BY run_id");
  std::vector<StageRunRecord> runs;
  while (s->Step()) runs.push_back(ReadRun(*s));
  return runs;
}

}  // namespace rovernav::store
