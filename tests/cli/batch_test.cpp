// rovernav batch (issue 32 items 2 and 3): a plan of per-sol vo over a simulated traverse of 3
// sols (the tiny_sols scene), run by local processes and through a real single-node Slurm array
// (tests/common/slurm_cluster.h), against the rows of the plain `vo --sol N` runs; a failed and a
// killed task re-run alone; bad plans refused with one line and nothing submitted.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/shared_scene.h"
#include "common/slurm_cluster.h"
#include "common/test_traverse.h"
#include "core/file_util.h"
#include "rovernav_binary.h"
#include "store/database.h"
#include "store/query.h"
#include "store/store.h"
#include "store/writer_lock.h"

extern char** environ;

namespace rovernav {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using rovernav::testing::kBinary;
using rovernav::testing::RunCommand;

constexpr int kSols = 3;  // tiny_sols: 9 frames, 3 per sol (tests/CMakeLists.txt)

// The results of vo, every column (blobs byte for byte), in a fixed order (tasks on one store run in any
// order).
std::string VoRows(const std::string& store_path) {
  store::Database db(store_path, store::OpenMode::kReadOnly);
  std::string all;
  for (const char* sql :
       {"SELECT * FROM vo_frames ORDER BY frame_id",
        "SELECT frame_id, hex(keypoints_left), hex(keypoints_right), hex(descriptors_left), "
        "hex(descriptors_right), hex(rel_covariance), hex(covariance) FROM vo_frames ORDER BY frame_id",
        "SELECT * FROM workload_counters WHERE stage = 'vo' ORDER BY frame_id, counter"}) {
    const auto rows = store::RunReadOnlyQuery(db, sql);
    all += std::string(sql) + ": " + std::to_string(rows.rows.size()) + " rows\n";
    for (const auto& r : rows.rows) {
      for (const auto& cell : r) all += cell.type + ":" + cell.text + "|";
      all += "\n";
    }
  }
  return all;
}

int Lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

json ReadJson(const fs::path& path) { return json::parse(ReadFileText(path)); }

class BatchTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("batch"));
    const auto scene = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny_sols", *dir_ / "scene");
    ASSERT_EQ(scene.simulation.exit_code, 0) << scene.simulation.err;
    scene_traverse_ = new fs::path(scene.dir / "traverse");
    base_ = new std::string((*dir_ / "base.sqlite").string());
    const auto ingest =
        RunCommand(kBinary + " --store '" + *base_ + "' ingest '" + (scene.dir / "traverse").string() + "'");
    ASSERT_EQ(ingest.exit_code, 0) << ingest.err;
    // The reference: the plain stage, one sol after another.
    const std::string reference = (*dir_ / "reference.sqlite").string();
    fs::copy_file(*base_, reference);
    for (int sol = 1; sol <= kSols; ++sol) {
      const auto vo = RunCommand(kBinary + " --store '" + reference + "' vo --sol " + std::to_string(sol));
      ASSERT_EQ(vo.exit_code, 0) << vo.err;
    }
    reference_rows_ = new std::string(VoRows(reference));
    store::Store store(*base_, store::OpenMode::kReadOnly);
    traverse_ = new std::string(store.ListTraverses().front().name);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete base_;
    delete reference_rows_;
    delete traverse_;
    delete scene_traverse_;
  }

  // A folder of this test's own with a copy of the ingested store and PLAN (plan.json) over it.
  fs::path MakePlan(const std::string& name, const json& plan) {
    const fs::path folder = *dir_ / name;
    fs::remove_all(folder);
    fs::create_directories(folder);
    fs::copy_file(*base_, folder / "store.sqlite");
    std::ofstream(folder / "plan.json") << plan.dump(2);
    return folder / "plan.json";
  }
  static json PerSolVoPlan() {
    return {{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"per", "sol"}}}}};
  }
  static testing::CommandResult Batch(const fs::path& plan, const std::string& args) {
    return RunCommand(kBinary + " batch '" + plan.string() + "' " + args);
  }
  static fs::path StoreOf(const fs::path& plan) { return plan.parent_path() / "store.sqlite"; }
  static json TaskState(const fs::path& plan, int id) {
    return ReadJson(fs::path(plan.string() + ".d") / "tasks" / (std::to_string(id) + ".json"));
  }
  // Sol 2's left images made unreadable in the plan's store, kept aside in a table to restore.
  static void BreakSol2Images(const fs::path& plan) {
    store::Store store(StoreOf(plan).string());
    store.db().Exec(
        "CREATE TABLE kept_images AS SELECT frame_id, left_image FROM frame_images "
        "WHERE frame_id IN (SELECT frame_id FROM frames WHERE sol = 2)");
    store.db().Exec(
        "UPDATE frame_images SET left_image = X'00' WHERE frame_id IN (SELECT frame_id FROM kept_images)");
  }
  static void RestoreSol2Images(const fs::path& plan) {
    store::Store store(StoreOf(plan).string());
    store.db().Exec(
        "UPDATE frame_images SET left_image = (SELECT left_image FROM kept_images k "
        "WHERE k.frame_id = frame_images.frame_id) WHERE frame_id IN (SELECT frame_id FROM kept_images)");
    store.db().Exec("DROP TABLE kept_images");
  }

  static fs::path* dir_;
  static std::string* base_;            // the ingested scene, copied by each test
  static std::string* reference_rows_;  // vo --sol 1, 2, 3 on a copy
  static std::string* traverse_;
  static fs::path* scene_traverse_;  // the scene's traverse folder (traverse.json)
};
fs::path* BatchTest::scene_traverse_ = nullptr;
fs::path* BatchTest::dir_ = nullptr;
std::string* BatchTest::base_ = nullptr;
std::string* BatchTest::reference_rows_ = nullptr;
std::string* BatchTest::traverse_ = nullptr;

TEST_F(BatchTest, LocalProcessesGiveThePerSolRowsAndASecondRunRunsNothing) {
  json plan_json = PerSolVoPlan();
  plan_json["config"] = "vo.json";  // the default, given to every task
  const fs::path plan = MakePlan("local", plan_json);
  std::ofstream(plan.parent_path() / "vo.json") << "{\"odometry_prior\": true}\n";
  const auto run = Batch(plan, "--local 2");
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("SQLite store: the tasks take its writer lock one at a time"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("3 tasks, 3 run now; 3 done, 0 failed"), std::string::npos) << run.out;
  EXPECT_EQ(VoRows(StoreOf(plan)), *reference_rows_);
  for (int id = 0; id < kSols; ++id) {
    const json state = TaskState(plan, id);
    EXPECT_EQ(state["state"], "done");
    EXPECT_EQ(state["attempts"], 1);
    EXPECT_EQ(state["task"], "vo traverse " + *traverse_ + " sol " + std::to_string(id + 1));
    const std::string log =
        ReadFileText(fs::path(plan.string() + ".d") / "logs" / (std::to_string(id) + ".log"));
    EXPECT_NE(log.find("== rovernav batch: task " + std::to_string(id) + " (vo traverse"), std::string::npos)
        << log;
    EXPECT_NE(log.find("3 frames processed"), std::string::npos) << log;
    EXPECT_NE(log.find(" vo --traverse " + *traverse_ + " --sol " + std::to_string(id + 1) + " --config " +
                       (plan.parent_path() / "vo.json").string()),
              std::string::npos)
        << log;
  }
  const auto status = Batch(plan, "--status");
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("3 tasks: 3 done, 0 running, 0 queued, 0 failed, 0 to do"), std::string::npos)
      << status.out;

  const std::string before = VoRows(StoreOf(plan));
  const auto again = Batch(plan, "--local 2");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("all 3 tasks done; nothing to run"), std::string::npos) << again.out;
  EXPECT_EQ(TaskState(plan, 0)["attempts"], 1);
  EXPECT_EQ(VoRows(StoreOf(plan)), before);
}

// Two sols to a task: 2 tasks ("sols 1-2", "sol 3"), each `vo --sol A-B`, give the rows of the
// per-sol runs; a per-sol map after them waits for the task whose range holds its sol.
TEST_F(BatchTest, SolsPerTaskGroupsConsecutiveSolsIntoOneTask) {
  json plan_json = PerSolVoPlan();
  plan_json["stages"][0]["sols_per_task"] = 2;
  plan_json["stages"].push_back(
      {{"stage", "map"}, {"per", "sol"}, {"after", {"vo"}}, {"args", {"--frames", "0", "4", "8"}}});
  const fs::path plan = MakePlan("sols-per-task", plan_json);
  const auto run = Batch(plan, "--local 2");
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("5 tasks, 5 run now; 5 done, 0 failed"), std::string::npos) << run.out;
  EXPECT_EQ(VoRows(StoreOf(plan)), *reference_rows_);
  const json tasks = ReadJson(fs::path(plan.string() + ".d") / "tasks.json")["tasks"];
  ASSERT_EQ(tasks.size(), 5u);
  EXPECT_EQ(tasks[0]["name"], "vo traverse " + *traverse_ + " sols 1-2");
  EXPECT_EQ(tasks[1]["name"], "vo traverse " + *traverse_ + " sol 3");
  EXPECT_EQ(tasks[0]["sol"], "1-2");
  EXPECT_EQ(tasks[2]["after"], json::array({0}));  // map sol 1
  EXPECT_EQ(tasks[3]["after"], json::array({0}));  // map sol 2
  EXPECT_EQ(tasks[4]["after"], json::array({1}));  // map sol 3
  for (int id = 0; id < 5; ++id) EXPECT_EQ(TaskState(plan, id)["state"], "done") << id;
}

// An ingest stage from the traverse's folder, two sols to a task, into a store that does not exist
// yet; vo per sol after it. Run one task at a time, the rows are those of one ingest and vo --sol N.
TEST_F(BatchTest, AnIngestStageIngestsBySolAndTheStagesAfterItWaitForTheirSols) {
  const fs::path folder = *dir_ / "ingest-plan";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const fs::path plan = folder / "plan.json";
  std::ofstream(plan) << json{{"store", "new.sqlite"},
                              {"stages",
                               {{{"stage", "ingest"},
                                 {"from", {fs::relative(*scene_traverse_, folder).string()}},
                                 {"per", "sol"},
                                 {"sols_per_task", 2}},
                                {{"stage", "vo"}, {"per", "sol"}, {"after", {"ingest"}}}}}}
                             .dump(2);
  const auto run = Batch(plan, "--local 1");
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("5 tasks, 5 run now; 5 done, 0 failed"), std::string::npos) << run.out;
  const json tasks = ReadJson(fs::path(plan.string() + ".d") / "tasks.json")["tasks"];
  ASSERT_EQ(tasks.size(), 5u);
  EXPECT_EQ(tasks[0]["name"], "ingest traverse " + *traverse_ + " sols 1-2");
  EXPECT_EQ(tasks[1]["name"], "ingest traverse " + *traverse_ + " sol 3");
  EXPECT_EQ(tasks[2]["after"], json::array({0}));  // vo sol 1
  EXPECT_EQ(tasks[4]["after"], json::array({1}));  // vo sol 3
  const std::string store = (folder / "new.sqlite").string();
  EXPECT_EQ(VoRows(store), *reference_rows_);
  // Every column but the clock's ingested_at, blobs byte for byte.
  store::Database a(*base_, store::OpenMode::kReadOnly), b(store, store::OpenMode::kReadOnly);
  for (const std::string table : {"traverses", "frames", "frame_images"}) {
    std::string columns;
    for (const auto& c : store::RunReadOnlyQuery(a, "SELECT name, type FROM pragma_table_info('" + table + "')").rows)
      if (c[0].text != "ingested_at") columns += (columns.empty() ? "" : ", ") + (c[1].text == "BLOB" ? "hex(" + c[0].text + ")" : c[0].text);
    const std::string sql = "SELECT " + columns + " FROM " + table + " ORDER BY 1";
    auto rows = [&](store::Database& db) {
      std::string all;
      for (const auto& r : store::RunReadOnlyQuery(db, sql).rows) {
        for (const auto& cell : r) all += cell.text + "|";
        all += "\n";
      }
      return all;
    };
    const std::string expected = rows(a);
    EXPECT_GT(Lines(expected), 0) << sql;
    EXPECT_EQ(rows(b), expected) << sql;
  }
  // The per-sol ingest itself: a sol without frames is refused.
  const auto none = RunCommand(kBinary + " --store '" + store + "' ingest '" + scene_traverse_->string() + "' --sol 8");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_EQ(Lines(none.err), 1) << none.err;
  EXPECT_NE(none.err.find("traverse.json: no frames on sol 8"), std::string::npos) << none.err;
  const auto again = Batch(plan, "--local 2");
  EXPECT_NE(again.out.find("all 5 tasks done; nothing to run"), std::string::npos) << again.out;
  // The store exists now: --status only reads it, even while a writer holds it.
  store::Store writer(store);
  const auto status = RunCommand("ROVERNAV_STORE_WAIT_S=0 " + kBinary + " batch '" + plan.string() + "' --status");
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("5 tasks: 5 done"), std::string::npos) << status.out;
}

TEST_F(BatchTest, AFailedTaskIsListedWithItsErrorAndReRunsAlone) {
  const fs::path plan = MakePlan("failed", PerSolVoPlan());
  BreakSol2Images(plan);
  const auto run = Batch(plan, "--local 2");
  EXPECT_EQ(run.exit_code, 1) << run.out;
  EXPECT_EQ(Lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(plan.string() + ": 1 of 3 tasks failed"), std::string::npos) << run.err;
  const auto status = Batch(plan, "--status");
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("3 tasks: 2 done, 0 running, 0 queued, 1 failed, 0 to do"), std::string::npos)
      << status.out;
  EXPECT_NE(status.out.find("failed   vo traverse " + *traverse_ + " sol 2"), std::string::npos)
      << status.out;
  EXPECT_NE(status.out.find("exit 1: rovernav vo: frame"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("left image"), std::string::npos) << status.out;
  EXPECT_EQ(TaskState(plan, 1)["state"], "failed");

  RestoreSol2Images(plan);
  const auto rerun = Batch(plan, "--local 2");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
  EXPECT_NE(rerun.out.find("3 tasks, 1 run now; 3 done, 0 failed"), std::string::npos) << rerun.out;
  EXPECT_NE(rerun.out.find("task 1 vo traverse " + *traverse_ + " sol 2: done"), std::string::npos)
      << rerun.out;
  EXPECT_EQ(TaskState(plan, 0)["attempts"], 1);
  EXPECT_EQ(TaskState(plan, 1)["attempts"], 2);
  EXPECT_EQ(TaskState(plan, 2)["attempts"], 1);
  EXPECT_EQ(VoRows(StoreOf(plan)), *reference_rows_);
}

TEST_F(BatchTest, AKilledTaskReRunsToTheRowsOfAnUninterruptedRun) {
  const fs::path plan = MakePlan("killed", PerSolVoPlan());
  const std::string plan_text = plan.string();
  std::vector<std::string> argv = {kBinary, "batch", plan_text, "--local", "1"};
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, (plan.parent_path() / "batch.out").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t batch = -1;
  ASSERT_EQ(posix_spawn(&batch, args[0], &actions, nullptr, args.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // The first task's stage process, once the task has recorded it; killed a moment into its run.
  const fs::path state = fs::path(plan_text + ".d") / "tasks" / "0.json";
  long child = 0;
  for (int i = 0; i < 600 && child == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      if (fs::exists(state)) child = ReadJson(state).value("child_pid", 0L);
    } catch (const json::exception&) {
    }
  }
  ASSERT_GT(child, 0) << "task 0 never started its stage";
  // Killed once it holds the store's writer lock: the stage has opened the store and is running.
  for (int i = 0; i < 5000 && !store::CurrentWriter(StoreOf(plan).string()); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(kill(static_cast<pid_t>(child), SIGKILL), 0) << "the stage had ended before the kill";
  int status = 0;
  ASSERT_EQ(waitpid(batch, &status, 0), batch);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1)
      << ReadFileText(plan.parent_path() / "batch.out");
  EXPECT_EQ(TaskState(plan, 0)["state"], "failed");
  EXPECT_EQ(TaskState(plan, 0)["exit_code"], 137);
  const auto listed = Batch(plan, "--status");
  EXPECT_NE(listed.out.find("exit 137: killed by signal 9"), std::string::npos) << listed.out;

  const auto rerun = Batch(plan, "--local 1");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
  EXPECT_NE(rerun.out.find("task 0 vo traverse " + *traverse_ + " sol 1: done"), std::string::npos)
      << rerun.out;
  EXPECT_EQ(TaskState(plan, 0)["attempts"], 2);
  EXPECT_EQ(VoRows(StoreOf(plan)), *reference_rows_);
}

TEST_F(BatchTest, ASubmissionWhileATaskRunsIsRefused) {
  const fs::path plan = MakePlan("live", PerSolVoPlan());
  ASSERT_EQ(Batch(plan, "--local 1").exit_code, 0);
  // Task 1 recorded as running in this (live) process on this host.
  json state = TaskState(plan, 1);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  state["state"] = "running";
  state["host"] = host;
  state["pid"] = static_cast<long>(getpid());
  std::ofstream(fs::path(plan.string() + ".d") / "tasks" / "1.json") << state.dump();
  const std::string rows = VoRows(StoreOf(plan));
  const auto run = Batch(plan, "--local 1");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(Lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(plan.string() +
                         ": 1 task(s) of the last submission still running or queued; nothing submitted"),
            std::string::npos)
      << run.err;
  EXPECT_NE(Batch(plan, "--status").out.find("running  vo traverse"), std::string::npos);
  // A running record whose process is gone is a failed task, which a run re-runs.
  state["pid"] = 999999999L;
  std::ofstream(fs::path(plan.string() + ".d") / "tasks" / "1.json") << state.dump();
  EXPECT_NE(Batch(plan, "--status").out.find("ended without a result"), std::string::npos);
  const auto rerun = Batch(plan, "--local 1");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_NE(rerun.out.find("3 tasks, 1 run now"), std::string::npos) << rerun.out;
  EXPECT_EQ(VoRows(StoreOf(plan)), rows);  // vo found sol 2 complete
}

TEST_F(BatchTest, BadPlansExitOneWithOneLineAndSubmitNothing) {
  const json stage = {{"stage", "vo"}, {"per", "sol"}};
  const struct {
    std::string name;
    std::string text;  // the plan file
    std::string problem;
  } cases[] = {
      {"not-json", "{\"store\": \"store.sqlite\", ", "not JSON"},
      {"unknown-key", json{{"store", "store.sqlite"}, {"stages", {stage}}, {"sols", {1}}}.dump(),
       "unknown key 'sols'"},
      {"unknown-stage-key",
       json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"each", "sol"}}}}}.dump(),
       "stages[0]: unknown key 'each'"},
      {"unknown-stage", json{{"store", "store.sqlite"}, {"stages", {{{"stage", "warp"}}}}}.dump(),
       "unknown stage 'warp'"},
      {"per-sol-hazard",
       json{{"store", "store.sqlite"}, {"stages", {{{"stage", "hazard"}, {"per", "sol"}}}}}.dump(),
       "stage 'hazard' runs per traverse only"},
      {"cycle",
       json{{"store", "store.sqlite"},
            {"stages", {{{"stage", "vo"}, {"after", {"hazard"}}}, {{"stage", "hazard"}, {"after", {"vo"}}}}}}
           .dump(),
       "form a cycle (vo, hazard)"},
      {"after-unknown",
       json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"after", {"ingest"}}}}}}.dump(),
       "'ingest', which is not a stage of the plan"},
      {"reserved-arg",
       json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"args", {"--sol", "2"}}}}}}.dump(),
       "cannot set --sol"},
      {"no-store", json{{"store", "missing.sqlite"}, {"stages", {stage}}}.dump(),
       "missing.sqlite' does not exist"},
      {"store-absent", json{{"stages", {stage}}}.dump(), "\"store\" (a store path or URL) is required"},
      {"not-object", "[1, 2]", "the plan must be a JSON object"},
      {"no-stages", json{{"store", "store.sqlite"}, {"stages", json::array()}}.dump(),
       "\"stages\" (a non-empty array)"},
      {"stage-not-object", json{{"store", "store.sqlite"}, {"stages", {"vo"}}}.dump(),
       "stages[0]: must be an object"},
      {"stage-absent", json{{"store", "store.sqlite"}, {"stages", {{{"per", "sol"}}}}}.dump(),
       "stages[0]: \"stage\" is required"},
      {"twice", json{{"store", "store.sqlite"}, {"stages", {stage, stage}}}.dump(),
       "stages[1]: a second stage named 'vo'"},
      {"bad-per", json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"per", "site"}}}}}.dump(),
       "\"per\" must be \"sol\" or \"traverse\""},
      {"bad-name", json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"name", 3}}}}}.dump(),
       "\"name\" must be a string"},
      {"traverses-not-strings",
       json{{"store", "store.sqlite"}, {"traverses", {1}}, {"stages", {stage}}}.dump(),
       "\"traverses\" must be an array of strings"},
      {"no-config", json{{"store", "store.sqlite"}, {"config", "none.json"}, {"stages", {stage}}}.dump(),
       "none.json' does not exist"},
      {"bad-config", json{{"store", "store.sqlite"}, {"config", 1}, {"stages", {stage}}}.dump(),
       "\"config\" must be a file name"},
      {"no-rig",
       json{{"store", "store.sqlite"},
            {"stages", {{{"stage", "vo"}, {"per", "sol"}, {"args", {"--rig", "pancam"}}}}}}
           .dump(),
       "stage 'vo': "},
      {"no-traverse",
       json{{"store", "store.sqlite"}, {"traverses", {"elsewhere"}}, {"stages", {stage}}}.dump(),
       "traverse 'elsewhere' is not in store"},
      {"sols-per-task-zero",
       json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"per", "sol"}, {"sols_per_task", 0}}}}}
           .dump(),
       "\"sols_per_task\" must be a whole number from 1 to 100000"},
      {"sols-per-task-text",
       json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"per", "sol"}, {"sols_per_task", "2"}}}}}
           .dump(),
       "\"sols_per_task\" must be a whole number"},
      {"ingest-without-from", json{{"store", "store.sqlite"}, {"stages", {{{"stage", "ingest"}}}}}.dump(),
       "stage 'ingest' needs \"from\", its traverse folders"},
      {"from-on-vo", json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"from", {"x"}}}}}}.dump(),
       "\"from\" is for stage 'ingest'"},
      {"from-empty", json{{"store", "store.sqlite"}, {"stages", {{{"stage", "ingest"}, {"from", json::array()}}}}}.dump(),
       "\"from\" names no traverse folder"},
      {"from-missing",
       json{{"store", "store.sqlite"}, {"stages", {{{"stage", "ingest"}, {"from", {"no-such-folder"}}}}}}.dump(),
       "stage 'ingest': "},
      {"sols-per-task-per-traverse",
       json{{"store", "store.sqlite"}, {"stages", {{{"stage", "vo"}, {"sols_per_task", 2}}}}}.dump(),
       "\"sols_per_task\" needs \"per\": \"sol\""},
  };
  for (const auto& c : cases) {
    const fs::path plan = MakePlan("bad-" + c.name, json::object());
    std::ofstream(plan) << c.text;
    const std::string before = VoRows(StoreOf(plan));
    // Through Slurm's submission too for two of them: the plan is checked before anything runs.
    std::vector<std::string> modes = {"--local 2"};
    if (c.name == "unknown-key" || c.name == "no-store") modes.push_back("");
    for (const std::string& mode : modes) {
      const auto run = Batch(plan, mode);
      EXPECT_EQ(run.exit_code, 1) << c.name << " " << mode << ": " << run.out << run.err;
      EXPECT_EQ(Lines(run.err), 1) << c.name << ": " << run.err;
      EXPECT_EQ(run.err.rfind("rovernav batch: " + plan.string() + ": ", 0), 0u) << c.name << ": " << run.err;
      EXPECT_NE(run.err.find(c.problem), std::string::npos) << c.name << ": " << run.err;
    }
    EXPECT_FALSE(fs::exists(plan.string() + ".d")) << c.name;
    EXPECT_EQ(VoRows(StoreOf(plan)), before) << c.name;
  }
  // A task that is not in the last submission, a plan not submitted, Slurm absent.
  const fs::path plan = MakePlan("bad-task", PerSolVoPlan());
  auto run = Batch(plan, "--run-task 0");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(plan.string() + ": nothing submitted yet"), std::string::npos) << run.err;
  run = RunCommand("env PATH=/nonexistent " + kBinary + " batch '" + plan.string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(Lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(plan.string() + ": sbatch is not on PATH"), std::string::npos) << run.err;
  ASSERT_EQ(Batch(plan, "--local 1").exit_code, 0);
  run = Batch(plan, "--run-task 7");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(plan.string() + ": no task 7 (the last submission has 3 tasks)"), std::string::npos)
      << run.err;
  EXPECT_EQ(Batch(plan, "--local 1 --status").exit_code, 2);
  // A state file that is not one, and an sbatch that refuses the submission.
  std::ofstream(fs::path(plan.string() + ".d") / "tasks" / "0.json") << "{not json";
  run = Batch(plan, "--status");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("tasks/0.json: not a task state of rovernav batch"), std::string::npos) << run.err;
  fs::remove_all(plan.string() + ".d");
  const fs::path tools = plan.parent_path() / "tools";
  fs::create_directories(tools);
  std::ofstream(tools / "sbatch") << "#!/bin/sh\necho 'sbatch: error: Batch job submission failed: Invalid "
                                     "partition name specified' >&2\nexit 1\n";
  fs::permissions(tools / "sbatch", fs::perms::owner_all);
  run =
      RunCommand("env PATH='" + tools.string() + "':\"$PATH\" " + kBinary + " batch '" + plan.string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(Lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(plan.string() +
                         ": sbatch failed for stage 'vo' (exit 1): sbatch: error: Batch job submission "
                         "failed: Invalid partition name specified"),
            std::string::npos)
      << run.err;
}

TEST_F(BatchTest, SolSelectorsTakeTheirSolAndRefuseBadValues) {
  const fs::path plan = MakePlan("sol", PerSolVoPlan());
  const std::string store = StoreOf(plan).string();
  auto run = RunCommand(kBinary + " --store '" + store + "' vo --sol 9");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(Lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(store + ": traverse '" + *traverse_ + "' has no frames of rig 'locam' on sol 9"),
            std::string::npos)
      << run.err;
  run = RunCommand(kBinary + " --store '" + store + "' map --sol 9");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(store + ": traverse '" + *traverse_ + "' has no frames of rig 'locam' on sol 9"),
            std::string::npos)
      << run.err;
  run = RunCommand(kBinary + " --store '" + store + "' map --sol 2 --frames 0 4 5 --pose prior");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("2 frames processed"), std::string::npos)
      << run.out;  // positions 4 and 5 are on sol 2
  // A range of sols is the per-sol runs one after another; bad ranges are refused naming --sol.
  run = RunCommand(kBinary + " --store '" + store + "' vo --sol 1-3");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("9 frames processed"), std::string::npos) << run.out;
  EXPECT_EQ(VoRows(store), *reference_rows_);
  for (const std::string bad : {"2-1", "x", "1-", "-1", "1-2-3"}) {
    run = RunCommand(kBinary + " --store '" + store + "' vo --sol " + bad);
    EXPECT_EQ(run.exit_code, 2) << bad << ": " << run.err;  // a usage error, as CLI11's others
    EXPECT_EQ(run.err.rfind("--sol: '" + bad + "' is not", 0), 0u) << run.err;
    EXPECT_NE(run.err.find("--sol: '" + bad + "' is not a sol N or a range A-B"), std::string::npos) << run.err;
  }
  run = RunCommand(kBinary + " --store '" + store + "' map --sol 7-9");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("has no frames of rig 'locam' on sols 7-9"), std::string::npos) << run.err;
  run = RunCommand(kBinary + " simulate --preset tiny --frames-per-sol -1 --out '" +
                   (*dir_ / "nowhere").string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("path.frames_per_sol must be >= 0"), std::string::npos) << run.err;
  // The scene's frames carry their sols: 3 frames on each.
  store::Store read(*base_, store::OpenMode::kReadOnly);
  std::map<int, int> per_sol;
  for (const store::FrameInfo& f : read.ListFrames(read.ListTraverses().front().id)) ++per_sol[f.sol];
  EXPECT_EQ(per_sol, (std::map<int, int>{{1, 3}, {2, 3}, {3, 3}}));
}

// The same plan through a real Slurm: a 3-task array for vo and a dependent array for a
// per-traverse map after it, one log per task, the rows of the plain runs, and a second
// submission that submits nothing.
TEST_F(BatchTest, SlurmArrayGivesThePerSolRows) {
  if (const std::string missing = testing::SlurmCluster::Missing(); !missing.empty()) GTEST_SKIP() << missing;
  testing::SlurmCluster cluster(*dir_ / "slurm-cluster");
  ASSERT_TRUE(cluster.up()) << cluster.error();
  json plan_json = PerSolVoPlan();
  plan_json["stages"].push_back({{"stage", "map"}, {"after", {"vo"}}, {"args", {"--frames", "0"}}});
  const fs::path plan = MakePlan("slurm", plan_json);
  const auto submit = Batch(plan, "");
  ASSERT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  EXPECT_NE(submit.out.find("4 of 4 tasks submitted (Slurm array jobs "), std::string::npos) << submit.out;
  // While the arrays are in Slurm's queue: listed queued or running (squeue), and not submitted twice.
  const auto queued = Batch(plan, "--status");
  EXPECT_NE(queued.out.find(" 0 failed, 0 to do"), std::string::npos) << queued.out;
  const auto twice = Batch(plan, "");
  EXPECT_EQ(twice.exit_code, 1) << twice.out;
  EXPECT_NE(twice.err.find("still running or queued; nothing submitted"), std::string::npos) << twice.err;
  ASSERT_TRUE(cluster.WaitForEmptyQueue(300)) << "Slurm jobs still queued after 300 s";
  const auto status = Batch(plan, "--status");
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("4 tasks: 4 done, 0 running, 0 queued, 0 failed, 0 to do"), std::string::npos)
      << status.out;
  double vo_ended = 0;
  for (int id = 0; id < 4; ++id) {
    const json state = TaskState(plan, id);
    EXPECT_EQ(state["state"], "done") << id;
    EXPECT_NE(state["job_id"].get<std::string>().find("_" + std::to_string(id)), std::string::npos)
        << state.dump();
    const std::string log =
        ReadFileText(fs::path(plan.string() + ".d") / "logs" / (std::to_string(id) + ".log"));
    EXPECT_NE(log.find("== rovernav batch: task " + std::to_string(id) + " ("), std::string::npos) << log;
    EXPECT_NE(log.find("task " + std::to_string(id) + " done (exit 0)"), std::string::npos) << log;
    if (id < kSols) vo_ended = std::max(vo_ended, state["ended_unix"].get<double>());
  }
  EXPECT_GE(TaskState(plan, kSols)["started_unix"].get<double>(), vo_ended)
      << "map ran before vo's array ended";
  EXPECT_EQ(TaskState(plan, kSols)["task"], "map traverse " + *traverse_);
  EXPECT_EQ(VoRows(StoreOf(plan)), *reference_rows_);

  const auto again = Batch(plan, "");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("all 4 tasks done; nothing submitted"), std::string::npos) << again.out;
  EXPECT_TRUE(cluster.WaitForEmptyQueue(1));
}

// A per-sol stage after a per-sol stage, through a real Slurm: each map task waits for its sol's
// vo task alone, so it runs in that vo task's array task (one array job, no launch between
// them), with a log of its own. When the vo task fails, its map task is left to do, and the next
// submission runs the two again in one array task.
TEST_F(BatchTest, SlurmRunsAChainOfPerSolStagesInOneArrayTask) {
  if (const std::string missing = testing::SlurmCluster::Missing(); !missing.empty()) GTEST_SKIP() << missing;
  testing::SlurmCluster cluster(*dir_ / "slurm-chain-cluster");
  ASSERT_TRUE(cluster.up()) << cluster.error();
  json plan_json = PerSolVoPlan();
  plan_json["stages"].push_back(
      {{"stage", "map"}, {"per", "sol"}, {"after", {"vo"}}, {"args", {"--frames", "0", "4", "8"}}});
  const fs::path plan = MakePlan("slurm-chain", plan_json);
  BreakSol2Images(plan);
  const auto submit = Batch(plan, "");
  ASSERT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  const std::string prefix = "6 of 6 tasks submitted (Slurm array jobs ";
  const std::size_t at = submit.out.find(prefix);
  ASSERT_NE(at, std::string::npos) << submit.out;
  const std::string job =
      submit.out.substr(at + prefix.size(), submit.out.find(')', at) - at - prefix.size());
  EXPECT_EQ(job.find(' '), std::string::npos) << "more than one array job: " << submit.out;
  ASSERT_TRUE(cluster.WaitForEmptyQueue(300)) << "Slurm jobs still queued after 300 s";
  const auto status = Batch(plan, "--status");
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("6 tasks: 4 done, 0 running, 0 queued, 1 failed, 1 to do"), std::string::npos)
      << status.out;
  EXPECT_EQ(TaskState(plan, 1)["state"], "failed");  // vo sol 2
  EXPECT_EQ(TaskState(plan, 4)["state"], "queued");  // map sol 2: never ran
  for (int sol = 0; sol < kSols; ++sol) {
    const int vo = sol, map = kSols + sol;
    EXPECT_EQ(TaskState(plan, map)["job_id"], job + "_" + std::to_string(vo)) << sol;
    if (sol == 1) continue;
    EXPECT_EQ(TaskState(plan, map)["state"], "done") << sol;
    EXPECT_GE(TaskState(plan, map)["started_unix"].get<double>(),
              TaskState(plan, vo)["ended_unix"].get<double>())
        << sol;
    const fs::path logs = fs::path(plan.string() + ".d") / "logs";
    const std::string vo_log = ReadFileText(logs / (std::to_string(vo) + ".log"));
    const std::string map_log = ReadFileText(logs / (std::to_string(map) + ".log"));
    EXPECT_NE(vo_log.find("task " + std::to_string(map) + " (map traverse " + *traverse_ + " sol " +
                          std::to_string(sol + 1) + ") runs next in this array task"),
              std::string::npos)
        << vo_log;
    EXPECT_NE(map_log.find("task " + std::to_string(map) + " done (exit 0)"), std::string::npos) << map_log;
    EXPECT_EQ(map_log.find("task " + std::to_string(vo) + " "), std::string::npos) << map_log;
  }

  RestoreSol2Images(plan);
  const auto again = Batch(plan, "");
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("2 of 6 tasks submitted"), std::string::npos) << again.out;
  ASSERT_TRUE(cluster.WaitForEmptyQueue(300)) << "Slurm jobs still queued after 300 s";
  const auto done = Batch(plan, "--status");
  EXPECT_NE(done.out.find("6 tasks: 6 done, 0 running, 0 queued, 0 failed, 0 to do"), std::string::npos)
      << done.out;
  EXPECT_EQ(TaskState(plan, 4)["job_id"].get<std::string>(), TaskState(plan, 1)["job_id"].get<std::string>());
  EXPECT_EQ(VoRows(StoreOf(plan)), *reference_rows_);
}

}  // namespace
}  // namespace rovernav
