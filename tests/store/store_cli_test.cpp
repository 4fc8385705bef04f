// The store's promises as a user meets them through the binary: one-line errors naming the store
// (corrupt, truncated, held by another writer, full, read-only), `sql` admitting reads only, and
// concurrent writers and readers (issue 31 items 1, 2, 3 and 6).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/shared_scene.h"
#include "common/test_traverse.h"
#include "core/error.h"
#include "store/query.h"
#include "store/store.h"
#include "store/writer_lock.h"

namespace rovernav {
namespace {

namespace fs = std::filesystem;
using rovernav::testing::CommandResult;
using rovernav::testing::ReadTextOrEmpty;
using rovernav::testing::RunCommand;
using rovernav::testing::ShellQuoted;

const std::string kBinary = ROVERNAV_BINARY;

std::size_t Lines(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

using Child = rovernav::testing::BackgroundCommand;

// Every row of every table, each value exact (reals to 17 digits, blobs in hex), rows sorted: equal
// for two stores that hold the same rows whatever order they were written in.
std::string SortedRows(const std::string& store_path) {
  store::Database db(store_path, store::OpenMode::kReadOnly);
  std::string all;
  const auto tables = store::RunReadOnlyQuery(db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  for (const auto& table : tables.rows) {
    const std::string name = table[0].text;
    if (name == "schema_migrations") continue;  // applied_at is the time of the run
    std::string select;
    for (const auto& column : store::RunReadOnlyQuery(db, "SELECT name FROM pragma_table_info('" + name + "')").rows) {
      // A stage run's id and time follow the order and time the writers took their turns.
      if (name == "stage_runs" && (column[0].text == "run_id" || column[0].text == "created_at")) continue;
      const std::string c = "\"" + column[0].text + "\"";
      select += (select.empty() ? "" : " || '|' || ") +
                ("CASE typeof(" + c + ") WHEN 'real' THEN printf('%!.17g', " + c + ") ELSE quote(" + c + ") END");
    }
    std::vector<std::string> rows;
    for (const auto& row : store::RunReadOnlyQuery(db, "SELECT " + select + " FROM \"" + name + "\"").rows) {
      rows.push_back(row[0].text);
    }
    std::sort(rows.begin(), rows.end());
    all += "table " + name + " (" + std::to_string(rows.size()) + " rows)\n";
    for (const std::string& row : rows) all += row + "\n";
  }
  return all;
}

class StoreCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("store-cli"));
    rovernav::testing::WriteTestTraverse(*dir_ / "t", {.frames = 5, .width = 96, .height = 72, .two_rigs = true});
    ingested_ = new std::string((*dir_ / "ingested.sqlite").string());
    const auto ingest = RunCommand(kBinary + " --store " + ShellQuoted(*ingested_) + " ingest " + ShellQuoted((*dir_ / "t").string()));
    ASSERT_EQ(ingest.exit_code, 0) << ingest.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete ingested_;
  }
  void SetUp() override {
    work_ = *dir_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(work_);
    store_ = (work_ / "s.sqlite").string();
    fs::copy_file(*ingested_, store_, fs::copy_options::overwrite_existing);
  }
  void TearDown() override { fs::remove_all(work_); }
  std::string Command(const std::string& args, const std::string& store = "") const {
    return kBinary + " --store " + ShellQuoted(store.empty() ? store_ : store) + " " + args;
  }
  CommandResult Run(const std::string& args) const { return RunCommand(Command(args)); }

  static inline fs::path* dir_ = nullptr;
  static inline std::string* ingested_ = nullptr;
  fs::path work_;
  std::string store_;
};

TEST_F(StoreCliTest, SqlJsonKeepsTheColumnOrder) {
  const auto json = Run("sql --json \"SELECT 2 AS zeta, 'b' AS beta, 1 AS alpha\"");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_EQ(json.out, "[{\"zeta\":2,\"beta\":\"b\",\"alpha\":1}]\n");
  const auto frames = Run("sql --json \"SELECT timestamp_s, frame_id FROM frames ORDER BY frame_id LIMIT 1\"");
  ASSERT_EQ(frames.exit_code, 0) << frames.err;
  EXPECT_EQ(frames.out.rfind("[{\"timestamp_s\":", 0), 0u) << frames.out;
}

TEST_F(StoreCliTest, SqlRefusesAnythingButReadsInOneLine) {
  const std::string before = SortedRows(store_);
  const std::string other = (work_ / "other.sqlite").string();
  for (const std::string& query :
       {std::string("SELECT hex(fts3_tokenizer('simple'))"), "ATTACH " + ShellQuoted(other) + " AS other",
        std::string("PRAGMA writable_schema=1"), std::string("BEGIN"), std::string("SAVEPOINT a"),
        std::string("PRAGMA user_version = 1"), std::string("SELECT load_extension('x')"),
        "VACUUM INTO " + ShellQuoted((work_ / "copy.sqlite").string())}) {
    const auto r = Run("sql " + ShellQuoted(query));
    EXPECT_EQ(r.exit_code, 1) << query;
    EXPECT_EQ(Lines(r.err), 1u) << query << ": " << r.err;
    EXPECT_EQ(r.err.rfind("rovernav sql: refused", 0), 0u) << query << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << query << ": " << r.out;
  }
  EXPECT_FALSE(fs::exists(other));
  EXPECT_FALSE(fs::exists(work_ / "copy.sqlite"));
  EXPECT_EQ(SortedRows(store_), before);
  const auto pragma = Run("sql --csv \"PRAGMA table_info(frames)\"");
  EXPECT_EQ(pragma.exit_code, 0) << pragma.err;
  EXPECT_NE(pragma.out.find("timestamp_s"), std::string::npos);
}

// "rovernav CMD: STORE: WHAT" and nothing else on stderr, from each reader.
void ExpectReadersSay(const std::string& store, const std::string& what) {
  for (const std::string& args : {std::string("info"), std::string("sql 'SELECT 1'"), std::string("eval vo")}) {
    const auto r = RunCommand(kBinary + " --store " + ShellQuoted(store) + " " + args);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(Lines(r.err), 1u) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("rovernav ", 0), 0u) << args << ": " << r.err;
    EXPECT_NE(r.err.find(": " + store + ": " + what), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.err.find("PRAGMA"), std::string::npos) << r.err;
  }
}

TEST_F(StoreCliTest, ACorruptOrTruncatedStoreIsNamedInOneLine) {
  const std::string junk = (work_ / "junk.sqlite").string();
  std::ofstream(junk, std::ios::binary) << std::string(8192, '\x5a');
  ExpectReadersSay(junk, "not a rovernav store (file is not a database)");
  // A store cut inside its header.
  const std::string cut = (work_ / "cut.sqlite").string();
  fs::copy_file(store_, cut);
  fs::resize_file(cut, 60);
  ExpectReadersSay(cut, "not a rovernav store");
  // A store cut after its first pages: whatever reads a lost page says the store is corrupt.
  fs::resize_file(store_, fs::file_size(store_) / 3);
  const auto r = Run("sql 'SELECT count(*), sum(length(left_image)) FROM frame_images'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(Lines(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("rovernav sql: " + store_ + ": store is corrupt", 0), 0u) << r.err;
  const auto vo = Run("vo --rig locam");
  EXPECT_EQ(vo.exit_code, 1);
  EXPECT_EQ(Lines(vo.err), 1u) << vo.err;
  EXPECT_EQ(vo.err.rfind("rovernav vo: " + store_ + ": store is corrupt", 0), 0u) << vo.err;
}

TEST_F(StoreCliTest, ASecondWriterWaitsThenNamesTheStoreAndTheStageThatHoldsIt) {
  // A vo run that holds the store: the test's own writer stands in for it while a second vo waits.
  const auto start = std::chrono::steady_clock::now();
  {
    store::Store holder(store_);
    const auto r = RunCommand("ROVERNAV_STORE_WAIT_S=0.5 " + Command("vo --rig locam"));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(Lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("rovernav vo: " + store_ + ": store is being written by pid " + std::to_string(getpid()), 0), 0u)
        << r.err;
    EXPECT_NE(r.err.find("waiting 0.5 s"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("UNIQUE"), std::string::npos) << r.err;
  }
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.5);
  // Two real vo runs: the second waits for the first and finds its work done.
  Child first(Command("vo --rig locam"), work_, "first");
  Child second(Command("vo --rig locam"), work_, "second");
  const auto a = first.Wait(), b = second.Wait();
  EXPECT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE((a.out + b.out).find("already processed"), std::string::npos) << a.out << b.out;
}

TEST_F(StoreCliTest, InfoNamesAWriterAtWork) {
  store::Store holder(store_);
  const auto info = Run("info");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("being written by pid " + std::to_string(getpid())), std::string::npos) << info.out;
}

// Two writers and four readers at once, ROVERNAV_CONCURRENT_ROUNDS times (5 in the suite; the
// long-labelled store_concurrency_long runs 20): the writers take turns, no reader fails or sees a
// frame without its workload counters, and the store ends as after the two runs one by one.
TEST_F(StoreCliTest, TwoWritersAndFourReadersAtOnceEndAsASerialRun) {
  const char* rounds_env = std::getenv("ROVERNAV_CONCURRENT_ROUNDS");
  const int rounds = rounds_env ? std::atoi(rounds_env) : 5;
  ASSERT_GT(rounds, 0) << "ROVERNAV_CONCURRENT_ROUNDS=" << rounds_env;
  const std::string serial = (work_ / "serial.sqlite").string();
  fs::copy_file(*ingested_, serial);
  ASSERT_EQ(RunCommand(Command("vo --rig locam", serial)).exit_code, 0);
  ASSERT_EQ(RunCommand(Command("vo --rig navcam", serial)).exit_code, 0);
  const std::string expected = SortedRows(serial);
  ASSERT_NE(expected.find("table vo_frames (10 rows)"), std::string::npos) << expected.substr(0, 2000);

  // Each reader line: VO frames, their counters (11 per frame), and counters without a frame.
  const std::string consistency =
      "sql --csv \"SELECT (SELECT count(*) FROM vo_frames), (SELECT count(*) FROM workload_counters WHERE stage = 'vo'), "
      "(SELECT count(*) FROM workload_counters w WHERE stage = 'vo' AND NOT EXISTS "
      "(SELECT 1 FROM vo_frames v WHERE v.frame_id = w.frame_id))\"";
  for (int round = 0; round < rounds; ++round) {
    const std::string store = (work_ / ("round" + std::to_string(round) + ".sqlite")).string();
    fs::copy_file(*ingested_, store);
    std::vector<std::unique_ptr<Child>> writers, readers;
    const std::string tag = "r" + std::to_string(round);
    writers.push_back(std::make_unique<Child>(Command("vo --rig locam", store), work_, tag + "w0"));
    writers.push_back(std::make_unique<Child>(Command("vo --rig navcam", store), work_, tag + "w1"));
    const std::string loop = "for i in 1 2 3 4 5 6; do " + Command(consistency, store) + " || exit 1; done";
    readers.push_back(std::make_unique<Child>(loop, work_, tag + "r0"));
    readers.push_back(std::make_unique<Child>(loop, work_, tag + "r1"));
    readers.push_back(std::make_unique<Child>(Command("info", store), work_, tag + "r2"));
    readers.push_back(std::make_unique<Child>(Command("sql 'SELECT count(*) FROM frames'", store), work_, tag + "r3"));
    for (auto& w : writers) {
      const auto r = w->Wait();
      EXPECT_EQ(r.exit_code, 0) << "round " << round << ": " << r.err;
    }
    for (auto& reader : readers) {
      const auto r = reader->Wait();
      EXPECT_EQ(r.exit_code, 0) << "round " << round << ": " << r.err;
      EXPECT_TRUE(r.err.empty()) << r.err;
      std::istringstream lines(r.out);
      for (std::string line; std::getline(lines, line);) {
        int frames = -1, counters = -1, orphans = -1;
        if (std::sscanf(line.c_str(), "%d,%d,%d", &frames, &counters, &orphans) != 3) continue;
        EXPECT_EQ(counters, 11 * frames) << "round " << round << ": a reader saw half a frame: " << line;
        EXPECT_EQ(orphans, 0) << line;
        EXPECT_TRUE(frames == 0 || frames == 5 || frames == 10) << "a reader saw half a run: " << line;
      }
    }
    EXPECT_EQ(SortedRows(store), expected) << "round " << round;
    fs::remove(store);
  }
}

// Each writing stage of a tiny simulated scene (the rover-side ROIs with the locam rig and the
// shipped model; the orbital ROIs train theirs and write it), run on a full file system (a tmpfs with a few
// kilobytes free, and RLIMIT_FSIZE with SIGXFSZ ignored) and on a read-only one (a read-only bind
// mount): exit 1, one line naming the store, and the store exactly as before the run. The mounts
// are made in a private user and mount namespace (unshare -rm), so the test needs no privilege;
// where the kernel refuses that, the confined cases are skipped with a message.
struct Stage {
  std::string name;
  std::string args;  // SCENE stands for the scene directory, TRAVERSE for the traverse's name
};

class StageFailureTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("store-stage-failure"));
    stages_ = new std::vector<Stage>{
        {"ingest", "ingest SCENE/traverse"},
        {"vo", "vo --rig locam"},
        {"map", "map --rig navcam --pose truth --frames 0 1"},
        {"hazard", "hazard --pose truth --frames 0 1"},
        {"ingest-orbital", "ingest-orbital SCENE/orbital/ortho.tif --dem SCENE/orbital/dem.tif"},
        {"roi-tile", "roi --tile 2 --train-from SCENE"},
        {"roi-traverse", "roi --traverse TRAVERSE --rig locam"},
        {"localize", "localize --tile 2"},
        {"replay", "replay --sol 1"}};
    const auto scene = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny", *dir_ / "scene");
    ASSERT_EQ(scene.simulation.exit_code, 0) << scene.simulation.err;
    scene_ = new fs::path(scene.dir);
    // The store before each stage: the stages before it run one by one.
    const std::string chain = (*dir_ / "chain.sqlite").string();
    { store::Store create(chain); }
    for (const Stage& stage : *stages_) {
      fs::copy_file(chain, *dir_ / ("before-" + stage.name + ".sqlite"));
      const auto r = RunCommand(kBinary + " --store " + ShellQuoted(chain) + " " + Args(stage));
      ASSERT_EQ(r.exit_code, 0) << stage.name << ": " << r.err;
    }
    const auto probe = RunCommand("unshare -rm sh -c " +
                                  ShellQuoted("mount -t tmpfs -o size=64k tmpfs " + ShellQuoted(dir_->string()) + " && mount --bind " +
                                         ShellQuoted(dir_->string()) + " " + ShellQuoted(dir_->string())));
    can_mount_ = probe.exit_code == 0;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
    delete stages_;
  }
  static std::string Args(const Stage& stage) {
    std::string args = stage.args;
    auto replace = [&](const std::string& from, const std::string& to) {
      for (std::size_t at; (at = args.find(from)) != std::string::npos;) args.replace(at, from.size(), to);
    };
    replace("SCENE", ShellQuoted(scene_->string()));
    replace("TRAVERSE", "tiny-s1");
    return args;
  }
  void SetUp() override {
    work_ = *dir_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(work_);
  }
  void TearDown() override { fs::remove_all(work_); }

  // A fresh copy of the store before the stage, in DIR/s.sqlite.
  std::string Before(const Stage& stage, const fs::path& dir) const {
    fs::create_directories(dir);
    const std::string store = (dir / "s.sqlite").string();
    fs::copy_file(*dir_ / ("before-" + stage.name + ".sqlite"), store, fs::copy_options::overwrite_existing);
    return store;
  }
  static std::string Command(const Stage& stage, const std::string& store) {
    return kBinary + " --store " + ShellQuoted(store) + " " + Args(stage);
  }
  // exit 1, one line on stderr naming the store and saying what.
  // Progress lines may precede it (stderr is not a terminal); the error is the last line, alone.
  static void ExpectOneLine(const CommandResult& r, const Stage& stage, const std::string& store, const std::string& what) {
    EXPECT_EQ(r.exit_code, 1) << stage.name << ": " << r.err;
    ASSERT_FALSE(r.err.empty()) << stage.name;
    const std::size_t start = r.err.rfind('\n', r.err.size() - 2);
    const std::string last = r.err.substr(start == std::string::npos ? 0 : start + 1);
    EXPECT_EQ(last.rfind("rovernav ", 0), 0u) << stage.name << ": " << r.err;
    EXPECT_NE(last.find(store + ": " + what), std::string::npos) << stage.name << ": " << r.err;
    EXPECT_EQ(r.err.find("rovernav "), start == std::string::npos ? 0 : start + 1) << stage.name << ": " << r.err;
  }

  static inline fs::path* dir_ = nullptr;
  static inline fs::path* scene_ = nullptr;  // ctest's tiny scene, read only
  static inline std::vector<Stage>* stages_ = nullptr;
  static inline bool can_mount_ = false;
  fs::path work_;
};

TEST_F(StageFailureTest, EachWritingStageOnAFullFileSystemExitsOneAndLeavesTheStoreAsItWas) {
  if (!can_mount_) GTEST_SKIP() << "unshare -rm cannot mount a tmpfs here (user namespaces disabled?)";
  for (const Stage& stage : *stages_) {
    const fs::path outside = work_ / stage.name;
    const std::string store = Before(stage, outside);
    const std::string before = SortedRows(store);
    const fs::path mount = work_ / (stage.name + "-tmpfs");
    fs::create_directories(mount);
    const std::string inside = (mount / "s.sqlite").string();
    // The tmpfs holds the store and a filler that takes all but 40 KiB: room for the writer's
    // lock file (one page) and SQLite's 32 KiB shared-memory index, not for one WAL frame.
    const std::string m = ShellQuoted(mount.string());
    const std::string script =
        "mount -t tmpfs -o size=" + std::to_string(fs::file_size(store) / 1024 + 2048) + "k tmpfs " + m +
        " || exit 97; cp " + ShellQuoted(store) + " " + m + "/ || exit 98; dd if=/dev/zero of=" + m +
        "/filler bs=4096 2>/dev/null; truncate -s -40960 " + m + "/filler || exit 98; " + Command(stage, inside) +
        "; rc=$?; rm " + m + "/filler; cp " + m + "/s.sqlite* " + ShellQuoted(outside.string()) + "/; exit $rc";
    const auto r = RunCommand("unshare -rm sh -c " + ShellQuoted(script));
    ASSERT_NE(r.exit_code, 97) << "tmpfs mount failed: " << r.err;
    ASSERT_NE(r.exit_code, 98) << "setup failed: " << r.err;
    ExpectOneLine(r, stage, inside, "no room to write the store (");
    EXPECT_EQ(SortedRows(store), before) << stage.name << ": the store changed";
  }
}

TEST_F(StageFailureTest, EachWritingStageOverItsFileSizeLimitExitsOneAndLeavesTheStoreAsItWas) {
  for (const Stage& stage : *stages_) {
    const std::string store = Before(stage, work_ / stage.name);
    const std::string before = SortedRows(store);
    // 16 blocks (8 or 16 KiB): less than SQLite's 32 KiB shared-memory index of a WAL store.
    const auto r = RunCommand("sh -c " + ShellQuoted("trap '' XFSZ; ulimit -f 16 && " + Command(stage, store)));
    ExpectOneLine(r, stage, store, "no room to write the store (File too large)");
    EXPECT_EQ(SortedRows(store), before) << stage.name << ": the store changed";
  }
}

TEST_F(StageFailureTest, EachWritingStageOnAReadOnlyFileSystemExitsOneAndLeavesTheStoreAsItWas) {
  if (!can_mount_) GTEST_SKIP() << "unshare -rm cannot bind-mount here (user namespaces disabled?)";
  for (const Stage& stage : *stages_) {
    const fs::path dir = work_ / stage.name;
    const std::string store = Before(stage, dir);
    const std::string before = SortedRows(store);
    const std::string bytes = ReadTextOrEmpty(store);
    const std::string d = ShellQuoted(dir.string());
    const std::string script = "mount --bind " + d + " " + d + " && mount -o remount,bind,ro " + d + " " + d +
                               " || exit 97; " + Command(stage, store);
    const auto r = RunCommand("unshare -rm sh -c " + ShellQuoted(script));
    ASSERT_NE(r.exit_code, 97) << "read-only bind mount failed: " << r.err;
    ExpectOneLine(r, stage, store, "store is read-only");
    EXPECT_EQ(ReadTextOrEmpty(store), bytes) << stage.name << ": the store's bytes changed";
    EXPECT_EQ(SortedRows(store), before) << stage.name;
  }
}

}  // namespace
}  // namespace rovernav
