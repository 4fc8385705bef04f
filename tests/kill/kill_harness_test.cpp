// A kill at any moment of any long stage (issue 31 item 4). Each stage of the tiny simulated scene
// (ingest, ingest-orbital, vo, map of two frames, hazard, roi on a tile, training its model, and on
// a traverse with the shipped model, localize) runs on a copy of the store the stages before it
// made, and is sent SIGKILL after a seeded random delay drawn uniformly, in turn, from [0, T), from
// [0, T/10) after the stage's first progress line of work done, and from [T/2, T), T its
// uninterrupted wall time measured in the same run; then
// PRAGMA integrity_check must say ok, the same command is run again, and the store's rows must
// equal those of the uninterrupted run.
//
// Equal means every column byte for byte, except the columns that record the wall clock rather
// than a result: the timestamps ingested_at, created_at and applied_at (SQLite's 'now'), and the
// measured times map_frames.seconds, hazard_frames.seconds, localization_runs.association_s and
// localization_runs.solve_s. Those are compared as present (NOT NULL) only: two uninterrupted runs
// differ in them too. localize appends a run per invocation, so a kill that lands after its one
// transaction committed leaves one complete run and the re-run adds a second: each stored run's
// rows (run ids aside) must equal the uninterrupted run's. roi --train-from refuses to train a
// model that is stored already, so when the killed run had committed, the re-run's refusal (exit 1,
// one line) is what a user sees, and the rows must already be equal. stage_runs records each
// invocation that stored results, so a resumed run adds a row like the first: its rows compare
// as a set (ids and created_at aside).
//
// ROVERNAV_KILLS_PER_STAGE sets the kills per stage (default 2: ctest's kill_harness; 20:
// kill_harness_long, scripts/kill-harness); ROVERNAV_KILL_SEED the base seed (default 31).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "common/shared_scene.h"
#include "common/test_traverse.h"
#include "store/query.h"
#include "store/store.h"

namespace rovernav {
namespace {

namespace fs = std::filesystem;

const std::string kBinary = ROVERNAV_BINARY;

// Columns holding the wall clock, not a result (see the header comment).
const std::set<std::string> kClockColumns = {
    "traverses.ingested_at",        "orbital_tiles.ingested_at",        "roi_models.created_at",
    "localization_runs.created_at", "schema_migrations.applied_at",     "replay_runs.created_at",
    "map_frames.seconds",           "hazard_frames.seconds",            "localization_runs.association_s",
    "localization_runs.solve_s",    "stage_runs.created_at"};

// Tables of one row per stage invocation that stored results (schema 0016): a run resumed after
// a kill adds a second row with the same configuration, so these compare as the set of distinct
// rows, their ids blanked.
const std::set<std::string> kInvocationTables = {"stage_runs"};

// Tables whose rows belong to one localization run (a column run_id).
const std::set<std::string> kPerRunTables = {"localization_runs", "localized_poses", "landmark_positions",
                                             "localization_ties"};

int EnvInt(const char* name, int fallback) {
  const char* value = std::getenv(name);
  return value && *value ? std::atoi(value) : fallback;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The store's rows, table by table, sorted, each value exact (reals to 17 digits, blobs in hex),
// clock columns as "clock" or NULL. Rows of a per-run table are filed under their run id (the
// key) with the run id itself blanked, everything else under run 0.
using Rows = std::map<std::string, std::map<std::string, std::vector<std::string>>>;  // table -> run -> rows

Rows ReadRows(const std::string& store_path) {
  store::Database db(store_path, store::OpenMode::kReadOnly);
  Rows rows;
  const auto tables = store::RunReadOnlyQuery(db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  for (const auto& table : tables.rows) {
    const std::string name = table[0].text;
    const bool per_run = kPerRunTables.count(name) > 0;
    std::string select = per_run ? "run_id" : "0";
    for (const auto& column : store::RunReadOnlyQuery(db, "SELECT name FROM pragma_table_info('" + name + "')").rows) {
      const std::string c = "\"" + column[0].text + "\"";
      std::string value;
      if (kClockColumns.count(name + "." + column[0].text)) {
        value = "CASE WHEN " + c + " IS NULL THEN 'NULL' ELSE 'clock' END";
      } else if ((per_run || kInvocationTables.count(name)) && column[0].text == "run_id") {
        value = "'run'";
      } else {
        value = "CASE typeof(" + c + ") WHEN 'real' THEN printf('%!.17g', " + c + ") ELSE quote(" + c + ") END";
      }
      select += " || '|' || " + value;
    }
    auto& by_run = rows[name];
    for (const auto& row : store::RunReadOnlyQuery(db, "SELECT " + select + " FROM \"" + name + "\"").rows) {
      const std::string& text = row[0].text;
      const std::size_t bar = text.find('|');
      by_run[text.substr(0, bar)].push_back(text.substr(bar + 1));
    }
    for (auto& [run, list] : by_run) {
      std::sort(list.begin(), list.end());
      if (kInvocationTables.count(name)) list.erase(std::unique(list.begin(), list.end()), list.end());
    }
  }
  return rows;
}

// The rows of each stored localization run, as a list of one Rows per run (run ids dropped), and
// every other table's rows alone.
struct SplitRows {
  Rows shared;                   // tables outside kPerRunTables
  std::vector<Rows> runs;        // one per localization run, ordered by run id
};

SplitRows Split(const Rows& rows) {
  SplitRows split;
  std::map<std::string, Rows> runs;  // run id -> its tables
  for (const auto& [table, by_run] : rows) {
    if (!kPerRunTables.count(table)) {
      split.shared[table] = by_run;
      continue;
    }
    for (const auto& [run, list] : by_run) runs[run][table]["run"] = list;
  }
  // Ordered numerically by run id; each run lists every per-run table, empty ones included.
  std::vector<std::pair<long, Rows>> ordered;
  for (auto& [run, tables] : runs) {
    for (const std::string& table : kPerRunTables) {
      if (rows.count(table)) tables[table]["run"];
    }
    ordered.emplace_back(std::stol(run), std::move(tables));
  }
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [id, tables] : ordered) split.runs.push_back(std::move(tables));
  return split;
}

// A readable difference of two row sets: the first table that differs and a row on each side.
std::string Difference(const Rows& want, const Rows& got) {
  for (const auto& [table, by_run] : want) {
    const auto it = got.find(table);
    if (it == got.end()) return "table " + table + " missing";
    if (it->second == by_run) continue;
    std::ostringstream out;
    out << "table " << table << " differs:";
    for (const auto& [run, list] : by_run) {
      const auto other = it->second.find(run);
      const std::vector<std::string> empty;
      const auto& theirs = other == it->second.end() ? empty : other->second;
      out << " run " << run << ": " << list.size() << " rows wanted, " << theirs.size() << " stored";
      for (std::size_t i = 0; i < std::min(list.size(), theirs.size()); ++i) {
        if (list[i] != theirs[i]) {
          out << "; first differing row wanted " << list[i].substr(0, 300) << " stored " << theirs[i].substr(0, 300);
          break;
        }
      }
    }
    return out.str();
  }
  for (const auto& [table, by_run] : got) {
    if (!want.count(table)) return "table " + table + " not wanted";
  }
  return "";
}

std::string IntegrityCheck(const std::string& store_path) {
  store::Database db(store_path, store::OpenMode::kReadOnly);
  std::string all;
  for (const auto& row : store::RunReadOnlyQuery(db, "PRAGMA integrity_check").rows) all += row[0].text;
  return all;
}

// `rovernav --store STORE ARGS...` in a child process of its own (no shell between, so that the
// SIGKILL reaches rovernav), stdout and stderr in files.
class StageProcess {
 public:
  StageProcess(const std::vector<std::string>& args, const fs::path& log_stem)
      : out_(log_stem.string() + ".out"), err_(log_stem.string() + ".err") {
    pid_ = testing::StartWithOutput(args, out_, err_);
  }
  void Kill() const { kill(pid_, SIGKILL); }
  // The exit code, or -signal when a signal ended it.
  int Wait() {
    if (!ended_) {
      waitpid(pid_, &status_, 0);
      ended_ = true;
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : WIFSIGNALED(status_) ? -WTERMSIG(status_) : -1000;
  }
  bool Ended() {
    if (!ended_ && waitpid(pid_, &status_, WNOHANG) == pid_) ended_ = true;
    return ended_;
  }
  std::string Err() const { return ReadText(err_); }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool ended_ = false;
  std::string out_, err_;
};

// Whether a stage's stderr holds a progress line of work done ("hazard locam: 1/5"; stderr is no
// terminal, so core/progress.h prints a line per decile).
bool ShowsProgress(const std::string& err) {
  for (std::size_t at = err.find(": "); at != std::string::npos; at = err.find(": ", at + 1)) {
    std::size_t i = at + 2;
    const std::size_t digits = i;
    while (i < err.size() && std::isdigit(static_cast<unsigned char>(err[i]))) ++i;
    if (i > digits && i < err.size() && err[i] == '/' && err.compare(digits, i - digits, "0") != 0) return true;
  }
  return false;
}

struct Stage {
  std::string name;
  std::vector<std::string> args;  // "SCENE" stands for the scene folder, "TILE" for the image tile id
};

std::vector<Stage> Stages() {
  return {{"ingest", {"ingest", "SCENE/traverse"}},
          {"ingest-orbital", {"ingest-orbital", "SCENE/orbital/ortho.tif", "--dem", "SCENE/orbital/dem.tif"}},
          {"vo", {"vo"}},
          {"map", {"map", "--frames", "0", "1"}},
          {"hazard", {"hazard"}},
          {"roi-tile", {"roi", "--tile", "TILE", "--train-from", "SCENE"}},
          // The shipped rover model: roi-tile's --train-from covers a killed training and its model write.
          {"roi-traverse", {"roi", "--traverse", "tiny-s1", "--rig", "locam"}},
          {"localize", {"localize", "--tile", "TILE"}}};
}

struct StageRecord {
  std::string before_store;  // the store the stages before this one made
  std::string clean_store;   // ... and after this stage's uninterrupted run
  double clean_s = 0;
};

class KillHarnessTest : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("kill-harness"));
    const auto scene = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny", *dir_ / "scene");
    ASSERT_EQ(scene.simulation.exit_code, 0) << scene.simulation.err;
    scene_ = new fs::path(scene.dir);
    records_ = new std::map<std::string, StageRecord>;
    // The uninterrupted chain: each stage's store before and after it, and its wall time.
    const std::string chain = (*dir_ / "chain.sqlite").string();
    { store::Store create(chain); }
    for (const Stage& stage : Stages()) {
      StageRecord& record = (*records_)[stage.name];
      record.before_store = (*dir_ / ("before-" + stage.name + ".sqlite")).string();
      record.clean_store = (*dir_ / ("clean-" + stage.name + ".sqlite")).string();
      fs::copy_file(chain, record.before_store);
      const auto start = std::chrono::steady_clock::now();
      StageProcess run(Command(stage, chain), *dir_ / ("clean-" + stage.name));
      const int code = run.Wait();
      record.clean_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ASSERT_EQ(code, 0) << stage.name << ": " << run.Err();
      fs::copy_file(chain, record.clean_store);
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
    delete records_;
  }

  static std::vector<std::string> Command(const Stage& stage, const std::string& store) {
    std::vector<std::string> argv = {kBinary, "--store", store};
    for (std::string arg : stage.args) {
      if (arg.rfind("SCENE", 0) == 0) arg = scene_->string() + arg.substr(5);
      if (arg == "TILE") arg = "2";  // ingest-orbital stores the DEM (tile 1), then the image
      argv.push_back(arg);
    }
    return argv;
  }

  static inline fs::path* dir_ = nullptr;
  static inline fs::path* scene_ = nullptr;
  static inline std::map<std::string, StageRecord>* records_ = nullptr;
};

TEST_P(KillHarnessTest, AKilledStageReRunGivesTheUninterruptedRowsAndAnIntactStore) {
  const auto stages = Stages();
  const auto found = std::find_if(stages.begin(), stages.end(), [&](const Stage& s) { return s.name == GetParam(); });
  ASSERT_NE(found, stages.end());
  const Stage& stage = *found;
  const StageRecord& record = records_->at(stage.name);
  const SplitRows before = Split(ReadRows(record.before_store));
  const SplitRows clean = Split(ReadRows(record.clean_store));
  ASSERT_LE(clean.runs.size(), 1u) << "the uninterrupted chain runs localize once";

  const int kills = EnvInt("ROVERNAV_KILLS_PER_STAGE", 2);
  const int base_seed = EnvInt("ROVERNAV_KILL_SEED", 31);
  const int stage_index = static_cast<int>(found - stages.begin());
  int killed_running = 0, left_partial = 0, left_complete = 0, rerun_refused = 0, after_progress = 0;
  for (int kill = 0; kill < kills; ++kill) {
    SCOPED_TRACE(stage.name + " kill " + std::to_string(kill));
    std::seed_seq seed{base_seed, stage_index, kill};
    std::mt19937 rng(seed);
    // Three kinds of moment, in turn: anywhere in the run; after the first progress line of work
    // done, within a tenth of the run; and in its second half (the first half of a tiny scene's
    // run is mostly starting up and reading, and its writes are a few tens of milliseconds apart).
    // The 2 kills of the short run are of the first two kinds.
    const int kind = kill % 3;
    const bool after_progress_line = kind == 1;
    const double earliest_s = kind == 2 ? 0.5 * record.clean_s : 0.0;
    const double latest_s = after_progress_line ? 0.1 * record.clean_s : record.clean_s;
    double delay_s = std::uniform_real_distribution<double>(earliest_s, latest_s)(rng);
    const fs::path work = *dir_ / (stage.name + "-" + std::to_string(kill));
    fs::create_directories(work);
    const std::string store = (work / "s.sqlite").string();
    fs::copy_file(record.before_store, store);

    const auto started = std::chrono::steady_clock::now();
    StageProcess killed(Command(stage, store), work / "killed");
    if (after_progress_line) {
      // Stages without a progress line (ingest-orbital, localize) are killed after the delay alone.
      while (!killed.Ended() && !ShowsProgress(killed.Err()) &&
             std::chrono::steady_clock::now() - started < std::chrono::duration<double>(record.clean_s)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      ++after_progress;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    delay_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    killed.Kill();
    const int code = killed.Wait();
    if (code == -SIGKILL) {
      ++killed_running;
    } else {
      ASSERT_EQ(code, 0) << "the run ended before the kill at " << delay_s << " s, and failed: " << killed.Err();
    }
    ASSERT_EQ(IntegrityCheck(store), "ok") << "after the kill at " << delay_s << " s";
    const SplitRows after_kill = Split(ReadRows(store));
    const bool unchanged = after_kill.shared == before.shared && after_kill.runs == before.runs;
    const bool complete = after_kill.shared == clean.shared && after_kill.runs == clean.runs;
    left_partial += !unchanged && !complete;
    left_complete += complete;

    StageProcess rerun(Command(stage, store), work / "rerun");
    const int rerun_code = rerun.Wait();
    const std::string rerun_err = rerun.Err();
    const bool refused_trained_model = rerun_code == 1 && rerun_err.find("exists already; train under another --model name") !=
                                                              std::string::npos;
    if (refused_trained_model) {
      // roi --train-from after a run that committed: the model is stored, and so is everything else.
      ++rerun_refused;
      EXPECT_TRUE(complete) << "roi refused to re-train, but the killed run had not stored everything: "
                            << Difference(clean.shared, after_kill.shared);
      EXPECT_EQ(std::count(rerun_err.begin(), rerun_err.end(), '\n'), 1) << rerun_err;
    } else {
      ASSERT_EQ(rerun_code, 0) << "re-run after the kill at " << delay_s << " s: " << rerun_err;
    }
    ASSERT_EQ(IntegrityCheck(store), "ok") << "after the re-run";
    const SplitRows resumed = Split(ReadRows(store));
    EXPECT_EQ(Difference(clean.shared, resumed.shared), "") << "kill at " << delay_s << " s of " << record.clean_s;
    if (clean.runs.empty()) {
      EXPECT_EQ(resumed.runs.size(), before.runs.size());
    } else {
      // localize: one run, or two when the killed one had committed; each equal to the clean run.
      EXPECT_GE(resumed.runs.size(), 1u);
      EXPECT_LE(resumed.runs.size(), 2u);
      for (const Rows& run : resumed.runs) {
        EXPECT_EQ(Difference(clean.runs[0], run), "") << "kill at " << delay_s << " s of " << record.clean_s;
      }
    }
    fs::remove_all(work);
  }
  // One line per stage for docs/development.md's table (scripts/kill-harness prints them).
  std::printf("kill-harness %s: %d kills (%d after a progress line; %d while running, %d left a partial store, %d a "
              "complete one, %d re-runs refused to re-train a stored model), uninterrupted run %.2f s, %s\n",
              stage.name.c_str(), kills, after_progress, killed_running, left_partial, left_complete, rerun_refused,
              record.clean_s,
              HasFailure() ? "NOT ALL EQUAL" : "all re-runs equal, integrity ok");
}

INSTANTIATE_TEST_SUITE_P(Stages, KillHarnessTest,
                         ::testing::Values("ingest", "ingest-orbital", "vo", "map", "hazard", "roi-tile", "roi-traverse",
                                           "localize"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace rovernav
