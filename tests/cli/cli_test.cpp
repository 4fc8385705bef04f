// The rovernav binary as a user runs it: exit codes, messages, read-only sql, and crash safety
// of ingest (a child killed with SIGKILL mid-way, then re-run).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/test_traverse.h"
#include "store/query.h"
#include "store/store.h"
#include "rovernav_binary.h"

namespace rovernav {
namespace {

namespace fs = std::filesystem;
using rovernav::testing::RunCommand;

using rovernav::testing::kBinary;

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = rovernav::testing::MakeScratchDir(std::string("cli-") +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    store_ = (dir_ / "store.sqlite").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  testing::CommandResult Run(const std::string& args) {
    return RunCommand(kBinary + " --store '" + store_ + "' " + args);
  }
  fs::path dir_;
  std::string store_;
};

TEST_F(CliTest, VersionAndHelp) {
  const auto version = RunCommand(kBinary + " --version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("rovernav 0."), std::string::npos);
  for (const char* command : {"ingest", "ingest-orbital", "info", "sql"}) {
    const auto help = RunCommand(kBinary + " " + command + " --help");
    EXPECT_EQ(help.exit_code, 0) << command;
    EXPECT_NE(help.out.find("--help"), std::string::npos) << command;
  }
}

TEST_F(CliTest, BadUsageExitsTwo) {
  EXPECT_EQ(RunCommand(kBinary).exit_code, 2);
  EXPECT_EQ(RunCommand(kBinary + " no-such-command").exit_code, 2);
  EXPECT_EQ(Run("ingest").exit_code, 2);  // missing TRAVERSE_DIR
  EXPECT_EQ(Run("sql --csv --json 'SELECT 1'").exit_code, 2);
}

TEST_F(CliTest, IngestInfoAndSql) {
  rovernav::testing::WriteTestTraverse(dir_ / "t", {.frames = 6, .sols = 3, .two_rigs = true});
  const auto ingest = Run("ingest '" + (dir_ / "t").string() + "'");
  ASSERT_EQ(ingest.exit_code, 0) << ingest.err;
  EXPECT_NE(ingest.out.find("12 frames added"), std::string::npos) << ingest.out;
  const auto again = Run("ingest '" + (dir_ / "t").string() + "'");
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_NE(again.out.find("nothing added"), std::string::npos) << again.out;

  const auto info = Run("info");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("rig navcam: 6 frames"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("sols 1-3"), std::string::npos) << info.out;

  const auto table = Run("sql 'SELECT sol, count(*) AS n FROM frames GROUP BY sol'");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("(3 rows)"), std::string::npos) << table.out;
  const auto json = Run("sql --json 'SELECT sol, count(*) AS n FROM frames GROUP BY sol ORDER BY sol'");
  ASSERT_EQ(json.exit_code, 0);
  const auto rows = nlohmann::json::parse(json.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0]["sol"], 1);
  EXPECT_EQ(rows[0]["n"], 4);
  const auto csv = Run("sql --csv 'SELECT name FROM camera_rigs ORDER BY name'");
  EXPECT_EQ(csv.out, "name\nlocam\nnavcam\n");
}

TEST_F(CliTest, ReplayOfASolWithoutCountersExitsOne) {
  rovernav::testing::WriteTestTraverse(dir_ / "t", {});
  ASSERT_EQ(Run("ingest '" + (dir_ / "t").string() + "'").exit_code, 0);
  const auto result = Run("replay --sol 1");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("no stored workload counters"), std::string::npos) << result.err;
  EXPECT_EQ(Run("replay --sol 1 --workload paper").exit_code, 2);  // exclusive options
}

TEST_F(CliTest, SimulateRealismReportErrorsNameWhatIsWrong) {
  const std::string out = (dir_ / "scene").string();
  auto result = Run("simulate --preset tiny --out '" + out + "' --report-only");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("--report-only needs --realism-report"), std::string::npos) << result.err;
  fs::create_directories(dir_ / "empty");
  result = Run("simulate --preset tiny --out '" + out + "' --realism-report '" + (dir_ / "empty").string() + "'");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find((dir_ / "empty").string() + ": no real Navcam images"), std::string::npos) << result.err;
  EXPECT_FALSE(fs::exists(dir_ / "scene" / "traverse")) << "checked before simulating";
  // A real image (any PNG under m2020-navcam-raw) but nothing simulated to measure.
  fs::create_directories(dir_ / "real" / "m2020-navcam-raw");
  ASSERT_TRUE(cv::imwrite((dir_ / "real" / "m2020-navcam-raw" / "a.png").string(), cv::Mat(64, 64, CV_8U, cv::Scalar(90))));
  result = Run("simulate --preset tiny --out '" + out + "' --report-only --realism-report '" + (dir_ / "real").string() + "'");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("no traverse/ folder"), std::string::npos) << result.err;
}

TEST_F(CliTest, SqlRefusesToWrite) {
  rovernav::testing::WriteTestTraverse(dir_ / "t", {});
  ASSERT_EQ(Run("ingest '" + (dir_ / "t").string() + "'").exit_code, 0);
  const std::string before = rovernav::testing::StoreFingerprint(store_);
  for (const char* statement : {"DELETE FROM frames", "DROP TABLE frames", "UPDATE sites SET name = 'x'",
                                "INSERT INTO rovers (name) VALUES ('r')"}) {
    const auto result = Run(std::string("sql \"") + statement + "\"");
    EXPECT_EQ(result.exit_code, 1) << statement;
    EXPECT_FALSE(result.err.empty());
  }
  EXPECT_EQ(rovernav::testing::StoreFingerprint(store_), before);
}

TEST_F(CliTest, ErrorsNameTheFileAndExitOne) {
  rovernav::testing::WriteTestTraverse(dir_ / "t", {});
  fs::remove(dir_ / "t/locam/0001_R.png");
  const auto result = Run("ingest '" + (dir_ / "t").string() + "'");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("0001_R.png"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("missing right image"), std::string::npos) << result.err;
  // Progress lines may precede it; the error itself is the last line, alone.
  const std::string last_line = result.err.substr(result.err.rfind('\n', result.err.size() - 2) + 1);
  EXPECT_EQ(last_line.rfind("rovernav ingest: ", 0), 0u) << result.err;
  EXPECT_NE(last_line.find("missing right image"), std::string::npos) << result.err;
  const auto no_store = RunCommand(kBinary + " --store '" + (dir_ / "absent.sqlite").string() + "' info");
  EXPECT_EQ(no_store.exit_code, 1);
  EXPECT_NE(no_store.err.find("absent.sqlite"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "absent.sqlite"));
  const auto raster = Run("ingest-orbital '" + (dir_ / "t/locam/0000_L.png").string() + "'");
  EXPECT_EQ(raster.exit_code, 1);
  EXPECT_NE(raster.err.find("0000_L.png"), std::string::npos) << raster.err;
}

// Rows that must be identical between a killed-then-resumed ingest and a clean one.
std::string FrameRows(const std::string& store_path) {
  store::Database db(store_path, store::OpenMode::kReadOnly);
  std::string all;
  for (const char* query :
       {"SELECT frame_id, traverse_id, rig_id, sol, timestamp_s, left_sha256, right_sha256, width, height, "
        "length(left_image), length(right_image), truth_x_m, prior_y_m FROM frames JOIN frame_images "
        "USING (frame_id) ORDER BY frame_id",
        "SELECT name, site_id, rover_id, frames_expected FROM traverses", "SELECT * FROM camera_rigs",
        "SELECT * FROM sites", "SELECT * FROM rovers"}) {
    for (const auto& row : store::RunReadOnlyQuery(db, query).rows) {
      for (const auto& cell : row) all += cell.text + "|";
      all += "\n";
    }
  }
  return all;
}

TEST_F(CliTest, IngestKilledMidwayLosesNothingAndARerunCompletesIt) {
  const fs::path traverse = dir_ / "t";
  rovernav::testing::WriteTestTraverse(traverse, {.frames = 150, .width = 192, .height = 144});
  int err_pipe[2];
  ASSERT_EQ(pipe(err_pipe), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(err_pipe[1], STDERR_FILENO);
    close(err_pipe[0]);
    execl(kBinary.c_str(), kBinary.c_str(), "--store", store_.c_str(), "ingest", traverse.c_str(), "--batch-frames",
          "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(err_pipe[1]);
  // Wait for the frame-writing phase to report progress, then kill without warning.
  std::string seen;
  char buffer[256];
  while (seen.find("ingest frames: ") == std::string::npos) {
    const ssize_t n = read(err_pipe[0], buffer, sizeof buffer);
    if (n <= 0) break;
    seen.append(buffer, static_cast<std::size_t>(n));
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  close(err_pipe[0]);
  ASSERT_NE(seen.find("ingest frames: "), std::string::npos) << seen;

  int committed = 0;
  {
    store::Store partial(store_, store::OpenMode::kReadOnly);
    committed = partial.CountFrames(partial.ResolveTraverse("").id);
    const auto integrity = store::RunReadOnlyQuery(partial.db(), "SELECT * FROM pragma_integrity_check");
    EXPECT_EQ(integrity.rows[0][0].text, "ok");
  }
  EXPECT_GT(committed, 0);
  if (WIFSIGNALED(status)) {
    EXPECT_LT(committed, 150) << "killed after the last commit";
  }

  const auto rerun = Run("ingest '" + traverse.string() + "'");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  const std::string clean_store = (dir_ / "clean.sqlite").string();
  ASSERT_EQ(RunCommand(kBinary + " --store '" + clean_store + "' ingest '" + traverse.string() + "'").exit_code, 0);
  EXPECT_EQ(FrameRows(store_), FrameRows(clean_store));
  store::Store resumed(store_, store::OpenMode::kReadOnly);
  EXPECT_EQ(store::RunReadOnlyQuery(resumed.db(), "SELECT * FROM pragma_integrity_check").rows[0][0].text, "ok");
}

TEST(CliLocalizeTest, LocalizeErrorsExitOneAndLeaveTheStoreUntouched) {
  const fs::path dir = rovernav::testing::MakeScratchDir("cli-localize");
  const std::string store = (dir / "store.sqlite").string();
  rovernav::testing::WriteTestTraverse(dir / "t", {});
  ASSERT_EQ(RunCommand(kBinary + " --store '" + store + "' ingest '" + (dir / "t").string() + "'").exit_code, 0);
  const std::string before = rovernav::testing::StoreFingerprint(store);
  EXPECT_EQ(RunCommand(kBinary + " --store '" + store + "' localize").exit_code, 2);  // --tile is required
  const auto no_tile = RunCommand(kBinary + " --store '" + store + "' localize --tile 7");
  EXPECT_EQ(no_tile.exit_code, 1);
  EXPECT_NE(no_tile.err.find("no orbital tile with id 7"), std::string::npos) << no_tile.err;
  std::ofstream(dir / "scale.json") << R"({"vo_sigma_scale": [2, 3]})";
  const auto bad_scale =
      RunCommand(kBinary + " --store '" + store + "' localize --tile 7 --config '" + (dir / "scale.json").string() + "'");
  EXPECT_EQ(bad_scale.exit_code, 1);
  EXPECT_NE(bad_scale.err.find("scale.json: vo_sigma_scale: expected 6 numbers, not 2"), std::string::npos) << bad_scale.err;
  const auto no_run = RunCommand(kBinary + " --store '" + store + "' eval localize --json");
  EXPECT_EQ(no_run.exit_code, 1);
  EXPECT_NE(no_run.err.find("no localization run"), std::string::npos) << no_run.err;
  EXPECT_EQ(rovernav::testing::StoreFingerprint(store), before);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rovernav
