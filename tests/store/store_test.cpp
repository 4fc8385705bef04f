#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "common/test_traverse.h"
#include "core/error.h"
#include "store/blob.h"
#include "store/migrations.h"
#include "store/query.h"
#include "store/store.h"
#include "store/writer_lock.h"

namespace rovernav::store {
namespace {

TEST(BlobCodec, SeededRandomRoundTrips) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 500; ++trial) {
    const std::uint32_t rows = 1 + rng() % 20, cols = 1 + rng() % 9;
    std::vector<double> values(rows * cols);
    for (double& v : values) v = std::uniform_real_distribution<double>(-1e6, 1e6)(rng);
    const auto blob = EncodeArray<double>(values, {rows, cols});
    std::vector<std::uint32_t> shape;
    EXPECT_EQ(DecodeArray<double>(blob, "test", &shape), values);
    EXPECT_EQ(shape, (std::vector<std::uint32_t>{rows, cols}));
    std::vector<std::uint16_t> small(rows);
    for (auto& v : small) v = static_cast<std::uint16_t>(rng());
    EXPECT_EQ(DecodeArray<std::uint16_t>(EncodeArray<std::uint16_t>(small, {rows}), "test"), small);
  }
}

TEST(BlobCodec, LayoutIsLittleEndianWithHeader) {
  const std::vector<std::int32_t> values = {1, 258};
  const auto blob = EncodeArray<std::int32_t>(values, {2});
  ASSERT_EQ(blob.size(), 8u + 4u + 8u);
  EXPECT_EQ(std::string(blob.begin(), blob.begin() + 4), "RNA1");
  EXPECT_EQ(blob[4], static_cast<std::uint8_t>(DType::kI32));
  EXPECT_EQ(blob[5], 1);
  EXPECT_EQ(blob[8], 2);       // extent, little-endian
  EXPECT_EQ(blob[12], 1);      // first element
  EXPECT_EQ(blob[16], 2);      // 258 = 0x0102, low byte first
  EXPECT_EQ(blob[17], 1);
}

TEST(BlobCodec, RejectsMalformedBlobs) {
  const std::vector<float> values = {1.f, 2.f, 3.f};
  auto blob = EncodeArray<float>(values, {3});
  auto truncated = blob;
  truncated.pop_back();
  EXPECT_THROW(DecodeArray<float>(truncated, "x"), StoreError);
  auto bad_magic = blob;
  bad_magic[0] = 'X';
  EXPECT_THROW(DecodeArray<float>(bad_magic, "x"), StoreError);
  try {
    DecodeArray<double>(blob, "frames.keypoints of frame 3");
    FAIL() << "wrong dtype accepted";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("frames.keypoints of frame 3"), std::string::npos);
  }
  EXPECT_THROW(EncodeArray<float>(values, {4}), StoreError);
}

// Found while writing tests/fuzz/fuzz_blob: four extents of 65536 multiply to 2^64, which wrapped to 0 and
// matched a blob without data, so a 2^64-element array decoded from 24 bytes.
TEST(BlobCodec, ExtentsWhoseProductWrapsAreRefused) {
  std::vector<std::uint8_t> blob = EncodeArray<std::uint8_t>(std::span<const std::uint8_t>(), {0, 1, 1, 1});
  for (int i = 0; i < 4; ++i) {
    blob[8 + 4 * i] = 0;
    blob[8 + 4 * i + 1] = 0;
    blob[8 + 4 * i + 2] = 1;  // 65536, little-endian
    blob[8 + 4 * i + 3] = 0;
  }
  try {
    DecodeBlob(blob, "frames.keypoints of frame 5");
    FAIL() << "a 2^64-element shape decoded from " << blob.size() << " bytes";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("frames.keypoints of frame 5: shape needs more data bytes"), std::string::npos)
        << e.what();
  }
  // A zero extent after large ones is an empty array, as the encoder writes it.
  const auto empty = EncodeArray<float>(std::span<const float>(), {100000, 70000, 0});
  std::vector<std::uint32_t> shape;
  EXPECT_TRUE(DecodeArray<float>(empty, "x", &shape).empty());
  EXPECT_EQ(shape, (std::vector<std::uint32_t>{100000, 70000, 0}));
}

TEST(Migrations, FreshStoreIsAtLatestVersionAndRecordsEachMigration) {
  Store store(":memory:");
  const auto& migrations = BuiltinMigrations();
  ASSERT_FALSE(migrations.empty());
  EXPECT_EQ(migrations.front().version, 1);
  EXPECT_EQ(store.schema_version(), migrations.back().version);
  const auto rows = RunReadOnlyQuery(store.db(), "SELECT version, name FROM schema_migrations ORDER BY version");
  ASSERT_EQ(rows.rows.size(), migrations.size());
  EXPECT_EQ(rows.rows[0][1].text, "foundation");
}

TEST(Migrations, UpgradesAnOlderStoreInOrder) {
  Database db(":memory:", OpenMode::kReadWrite);
  std::vector<Migration> first = {BuiltinMigrations().front()};
  Migrate(db, first);
  EXPECT_EQ(SchemaVersion(db), 1);
  std::vector<Migration> later = first;
  later.push_back({2, "extra", "CREATE TABLE extra (x INTEGER);"});
  Migrate(db, later);
  EXPECT_EQ(SchemaVersion(db), 2);
  db.Exec("INSERT INTO extra VALUES (1)");
  Migrate(db, later);  // idempotent
  EXPECT_EQ(SchemaVersion(db), 2);
}

// Migration 0008 moves the image bytes out of `frames`; a store written before it keeps them.
TEST(Migrations, FrameImagesMoveToTheirOwnTableWithTheirBytes) {
  Database db(":memory:", OpenMode::kReadWrite);
  std::vector<Migration> before;
  for (const Migration& m : BuiltinMigrations())
    if (m.version < 8) before.push_back(m);
  Migrate(db, before);
  db.Exec("INSERT INTO sites VALUES (1, 's', 'Mars', 3396190, 0, 18, 77, 0)");
  db.Exec("INSERT INTO rovers VALUES (1, 'r')");
  db.Exec("INSERT INTO camera_rigs VALUES (1, 1, 'locam', 4, 3, 1, 1, 2, 1.5, x'00', 4, 3, 1, 1, 2, 1.5, x'00', x'00', x'00', 0.1)");
  db.Exec("INSERT INTO traverses (traverse_id, name, site_id, rover_id, source_dir, manifest_sha256, frames_expected) "
          "VALUES (1, 't', 1, 1, '/d', 'h', 1)");
  db.Exec("INSERT INTO frames (frame_id, traverse_id, rig_id, sol, timestamp_s, left_image, right_image, left_sha256, "
          "right_sha256, left_path, right_path, width, height, bit_depth, channels) "
          "VALUES (7, 1, 1, 1, 0.5, x'010203', x'0405', 'l', 'r', 'a.png', 'b.png', 4, 3, 8, 1)");
  Migrate(db, BuiltinMigrations());
  const auto moved = RunReadOnlyQuery(db, "SELECT frame_id, hex(left_image), hex(right_image) FROM frame_images");
  ASSERT_EQ(moved.rows.size(), 1u);
  EXPECT_EQ(moved.rows[0][0].text, "7");
  EXPECT_EQ(moved.rows[0][1].text, "010203");
  EXPECT_EQ(moved.rows[0][2].text, "0405");
  const auto columns =
      RunReadOnlyQuery(db, "SELECT count(*) FROM pragma_table_info('frames') WHERE name LIKE '%_image'");
  EXPECT_EQ(columns.rows[0][0].text, "0");
}

TEST(Migrations, FailedMigrationRollsBackEntirely) {
  Database db(":memory:", OpenMode::kReadWrite);
  std::vector<Migration> migrations = {{1, "good", "CREATE TABLE a (x INTEGER);"},
                                       {2, "bad", "CREATE TABLE b (x INTEGER); CREATE TABLE a (y);"}};
  EXPECT_THROW(Migrate(db, migrations), StoreError);
  EXPECT_EQ(SchemaVersion(db), 1);
  const auto tables = RunReadOnlyQuery(db, "SELECT count(*) FROM sqlite_master WHERE name = 'b'");
  EXPECT_EQ(tables.rows[0][0].text, "0");
}

TEST(Migrations, RefusesAStoreWrittenByANewerRovernav) {
  const auto dir = testing::MakeScratchDir("newer-store");
  const std::string path = (dir / "newer.sqlite").string();
  {
    Store store(path);
    store.db().Exec("PRAGMA user_version = 999");
  }
  try {
    Store store(path);
    FAIL() << "newer store opened";
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("999"), std::string::npos) << message;
    EXPECT_NE(message.find(std::to_string(BuiltinMigrations().back().version)), std::string::npos) << message;
    EXPECT_NE(message.find("newer rovernav"), std::string::npos) << message;
  }
  EXPECT_THROW(Store(path, OpenMode::kReadOnly), StoreError);
  std::filesystem::remove_all(dir);
}

TEST(Transaction, RollsBackUnlessCommitted) {
  Store store(":memory:");
  {
    Transaction transaction(store.db());
    store.InsertRover("never");
  }
  EXPECT_FALSE(store.FindRover("never"));
  {
    Transaction transaction(store.db());
    store.InsertRover("kept");
    transaction.Commit();
  }
  EXPECT_TRUE(store.FindRover("kept"));
}

StereoRig MakeRig() {
  StereoRig rig;
  rig.name = "locam";
  rig.left = {512, 384, 394.0, 395.0, 255.5, 191.5, {0.01, -0.002, 0.0001, 0.0002, 0.0}};
  rig.right = rig.left;
  rig.right.fx = 393.0;
  rig.T_right_left = MakeRigid({-0.12, 0.001, 0}, Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY())));
  rig.T_body_left = MakeRigid({0.3, 0.06, 0.5}, Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5));
  return rig;
}

void ExerciseStore(Store& store) {
  SiteRecord site{{}, "Jezero", "Mars", 3396190, 0, 18.4447, 77.4508, -2500};
  const SiteId site_id = store.InsertSite(site);
  EXPECT_EQ(store.GetSite(site_id).name, "Jezero");
  EXPECT_FALSE(store.FindSite("Gale"));
  EXPECT_THROW(store.GetSite(SiteId{999}), NotFoundError);
  const RoverId rover = store.InsertRover("percy");
  const StereoRig rig = MakeRig();
  const RigId rig_id = store.InsertRig(rover, rig);
  const RigRecord read = store.GetRig(rig_id);
  EXPECT_EQ(read.rig.left.fy, 395.0);
  EXPECT_EQ(read.rig.right.fx, 393.0);
  EXPECT_EQ(read.rig.left.distortion[3], 0.0002);
  EXPECT_LT((read.rig.T_right_left.matrix() - rig.T_right_left.matrix()).norm(), 1e-12);
  EXPECT_LT((read.rig.T_body_left.matrix() - rig.T_body_left.matrix()).norm(), 1e-12);
  TraverseRecord traverse{{}, "t1", site_id, rover, "/data/t1", "abc", 1, rig.name};
  const TraverseId traverse_id = store.InsertTraverse(traverse);
  EXPECT_EQ(store.GetTraverse(traverse_id).primary_rig, rig.name);
  EXPECT_EQ(store.ResolveRig(store.GetTraverse(traverse_id), "").id, rig_id) << "no name: the primary rig";
  EXPECT_TRUE(read.profile.empty() && read.profile_json.empty()) << "a rig ingested without a profile";
  EXPECT_EQ(store.ResolveTraverse("").id, traverse_id);
  EXPECT_THROW(store.ResolveTraverse("nope"), InputError);
  FrameRecord frame;
  frame.traverse_id = traverse_id;
  frame.rig_id = rig_id;
  frame.sol = 3;
  frame.timestamp_s = 12.5;
  frame.left_image = {1, 2, 3};
  frame.right_image = {4, 5};
  frame.left_sha256 = "l";
  frame.right_sha256 = "r";
  frame.width = 512;
  frame.height = 384;
  frame.T_site_body_truth = MakeRigid({1, 2, 3}, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())));
  const FrameId frame_id = store.InsertFrame(frame);
  const FrameRecord got = store.GetFrame(frame_id);
  EXPECT_EQ(got.left_image, frame.left_image);
  EXPECT_EQ(got.right_image, frame.right_image);
  EXPECT_FALSE(got.T_site_body_prior);
  ASSERT_TRUE(got.T_site_body_truth);
  EXPECT_LT((got.T_site_body_truth->matrix() - frame.T_site_body_truth->matrix()).norm(), 1e-12);
  EXPECT_EQ(store.FindFrame(traverse_id, rig_id, 12.5), frame_id);
  EXPECT_FALSE(store.FindFrame(traverse_id, rig_id, 13.0));
  EXPECT_EQ(store.ListFrames(traverse_id).size(), 1u);
  EXPECT_EQ(store.ListFrames(traverse_id, RigId{rig_id.value + 1}).size(), 0u);
  EXPECT_THROW(store.InsertFrame(frame), StoreError);  // UNIQUE (traverse, rig, timestamp)
  EXPECT_THROW(store.GetFrame(FrameId{12345}), NotFoundError);
}

TEST(Store, WorksInMemory) {
  Store store(":memory:");
  ExerciseStore(store);
}

TEST(Store, WorksOnANonAsciiPath) {
  const auto dir = testing::MakeScratchDir("non-ascii");
  const std::string path = (dir / "Gale-Krater-ä-火星.sqlite").string();
  {
    Store store(path);
    ExerciseStore(store);
  }
  Store reopened(path, OpenMode::kReadOnly);
  EXPECT_EQ(reopened.ListTraverses().size(), 1u);
  const auto mode = RunReadOnlyQuery(reopened.db(), "SELECT journal_mode FROM pragma_journal_mode");
  EXPECT_EQ(mode.rows[0][0].text, "wal");
  std::filesystem::remove_all(dir);
}

TEST(Query, RefusesWrites) {
  Store store(":memory:");
  EXPECT_THROW(RunReadOnlyQuery(store.db(), "DELETE FROM sites"), InputError);
  EXPECT_THROW(RunReadOnlyQuery(store.db(), "INSERT INTO rovers (name) VALUES ('x')"), InputError);
  EXPECT_THROW(RunReadOnlyQuery(store.db(), "SELECT 1; DROP TABLE sites"), InputError);
  EXPECT_THROW(RunReadOnlyQuery(store.db(), "SELEC nonsense"), InputError);
  const auto result = RunReadOnlyQuery(store.db(), "SELECT 1 AS one, 2.5 AS half, 'x' AS t, NULL AS n");
  ASSERT_EQ(result.rows.size(), 1u);
  EXPECT_EQ(result.columns[1], "half");
  EXPECT_EQ(result.rows[0][1].text, "2.5");
  EXPECT_EQ(result.rows[0][3].type, "NULL");
}


// One line, naming the file: the promise of every store error that reaches a user.
void ExpectOneLineNaming(const std::string& message, const std::string& path, const std::string& fragment) {
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  EXPECT_NE(message.find(fragment), std::string::npos) << message;
}

class StoreFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeScratchDir(std::string("store-file-") +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
    path_ = (dir_ / "s.sqlite").string();
    setenv("ROVERNAV_STORE_WAIT_S", "0.3", 1);
  }
  void TearDown() override {
    unsetenv("ROVERNAV_STORE_WAIT_S");
    std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
  std::string path_;
};

TEST_F(StoreFileTest, AFileThatIsNotADatabaseIsNamedAndRefusedInOneLine) {
  std::ofstream(path_, std::ios::binary) << std::string(4096, 'x');
  for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite}) {
    try {
      Store store(path_, mode);
      ADD_FAILURE() << "opened a file of x's";
    } catch (const StoreError& e) {
      ExpectOneLineNaming(e.what(), path_, "not a rovernav store (file is not a database)");
    }
  }
}

TEST_F(StoreFileTest, ATruncatedStoreIsNamedAndRefusedInOneLine) {
  {
    Store store(path_);
    ExerciseStore(store);
  }
  const auto full_size = std::filesystem::file_size(path_);
  std::filesystem::resize_file(path_, full_size / 2);
  try {
    Store store(path_, OpenMode::kReadOnly);
    // The header may survive: the first query that reaches a lost page must say so.
    store.ListTraverses();
    RunReadOnlyQuery(store.db(), "SELECT count(*) FROM frame_images");
    RunReadOnlyQuery(store.db(), "SELECT * FROM pragma_integrity_check");
    ADD_FAILURE() << "read a store truncated to half";
  } catch (const StoreError& e) {
    ExpectOneLineNaming(e.what(), path_, "store is corrupt");
  }
}

TEST_F(StoreFileTest, AConstraintFailureNamesTheStoreButNotTheStatement) {
  Store store(path_);
  store.InsertSite(SiteRecord{{}, "Jezero", "Mars", 3396190, 0, 0, 0, 0});
  try {
    store.InsertSite(SiteRecord{{}, "Jezero", "Mars", 3396190, 0, 0, 0, 0});
    FAIL() << "duplicate site stored";
  } catch (const StoreError& e) {
    ExpectOneLineNaming(e.what(), path_, "UNIQUE constraint failed: sites.name");
    EXPECT_EQ(std::string(e.what()).find("INSERT INTO"), std::string::npos) << e.what();
  }
}

TEST_F(StoreFileTest, ASecondWriterWaitsThenNamesTheStoreAndTheHolder) {
  Store first(path_);
  const auto start = std::chrono::steady_clock::now();
  try {
    Store second(path_);
    FAIL() << "two writers at once";
  } catch (const StoreError& e) {
    ExpectOneLineNaming(e.what(), path_, "store is being written by pid " + std::to_string(getpid()));
    EXPECT_NE(std::string(e.what()).find("store_test"), std::string::npos) << e.what();  // the holder's command
    EXPECT_NE(std::string(e.what()).find("0.3 s"), std::string::npos) << e.what();
  }
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(waited_s, 0.3);
  EXPECT_LT(waited_s, 3.0);
  ASSERT_TRUE(CurrentWriter(path_));
  EXPECT_NE(CurrentWriter(path_)->find("pid " + std::to_string(getpid())), std::string::npos);
}

TEST_F(StoreFileTest, ASecondWriterGetsTheStoreWhenTheFirstCloses) {
  setenv("ROVERNAV_STORE_WAIT_S", "20", 1);
  auto first = std::make_unique<Store>(path_);
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    first.reset();
  });
  const auto start = std::chrono::steady_clock::now();
  Store second(path_);
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  closer.join();
  EXPECT_GE(waited_s, 0.25);
  EXPECT_LT(waited_s, 10.0);
  EXPECT_EQ(second.schema_version(), BuiltinMigrations().back().version);
}

TEST_F(StoreFileTest, AWriterKilledWithSigkillDoesNotBlockTheNext) {
  { Store create(path_); }
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    Store holder(path_);
    holder.db().Exec("BEGIN IMMEDIATE");
    holder.db().Exec("INSERT INTO rovers (name) VALUES ('half-written')");
    [[maybe_unused]] const ssize_t n = write(ready[1], "r", 1);
    pause();
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  ASSERT_TRUE(CurrentWriter(path_));
  EXPECT_NE(CurrentWriter(path_)->find("pid " + std::to_string(child)), std::string::npos);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  close(ready[0]);
  close(ready[1]);
  EXPECT_FALSE(CurrentWriter(path_)) << "a dead writer still named";
  Store next(path_);  // within the 0.3 s wait
  EXPECT_FALSE(next.FindRover("half-written"));
}

TEST_F(StoreFileTest, ReadersAreNotBlockedByAWriterAndSeeOnlyCommittedRows) {
  Store writer(path_);
  writer.InsertRover("committed");
  Transaction open_transaction(writer.db());
  writer.InsertRover("uncommitted");
  const auto start = std::chrono::steady_clock::now();
  Store reader(path_, OpenMode::kReadOnly);
  EXPECT_TRUE(reader.FindRover("committed"));
  EXPECT_FALSE(reader.FindRover("uncommitted"));
  EXPECT_EQ(RunReadOnlyQuery(reader.db(), "SELECT count(*) FROM rovers").rows[0][0].text, "1");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.25);
}

TEST_F(StoreFileTest, AMalformedWaitIsAnInputError) {
  setenv("ROVERNAV_STORE_WAIT_S", "ten", 1);
  EXPECT_THROW(Store store(path_), InputError);
  setenv("ROVERNAV_STORE_WAIT_S", "-1", 1);
  EXPECT_THROW(Store store(path_), InputError);
}

// Each refusal is one line that says what was refused.
void ExpectRefused(Database& db, const std::string& sql, const std::string& fragment) {
  try {
    RunReadOnlyQuery(db, sql);
    ADD_FAILURE() << "admitted: " << sql;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find("refused"), std::string::npos) << sql << " -> " << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << sql << " -> " << message;
  }
}

TEST_F(StoreFileTest, QueriesAdmitReadsOnly) {
  { Store create(path_); }
  const std::string attached = (dir_ / "other.sqlite").string();
  Store store(path_, OpenMode::kReadOnly);
  Database& db = store.db();
  ExpectRefused(db, "ATTACH '" + attached + "' AS other", "ATTACH");
  ExpectRefused(db, "DETACH main", "DETACH");
  ExpectRefused(db, "BEGIN", "BEGIN");
  ExpectRefused(db, "BEGIN IMMEDIATE", "BEGIN");
  ExpectRefused(db, "COMMIT", "COMMIT");
  ExpectRefused(db, "ROLLBACK", "ROLLBACK");
  ExpectRefused(db, "UPDATE sites SET name = 'x'", "UPDATE");
  EXPECT_THROW(RunReadOnlyQuery(db, "WITH x AS (SELECT 1) UPDATE sqlite_master SET sql = ''"), InputError);
  ExpectRefused(db, "SAVEPOINT s1", "SAVEPOINT");
  ExpectRefused(db, "PRAGMA writable_schema = 1", "PRAGMA writable_schema");
  ExpectRefused(db, "PRAGMA writable_schema", "PRAGMA writable_schema");
  ExpectRefused(db, "PRAGMA user_version = 5", "PRAGMA user_version = 5");
  ExpectRefused(db, "PRAGMA journal_mode = DELETE", "PRAGMA journal_mode");
  ExpectRefused(db, "PRAGMA optimize", "PRAGMA optimize");
  ExpectRefused(db, "SELECT hex(fts3_tokenizer('simple'))", "fts3_tokenizer");
  ExpectRefused(db, "SELECT fts3_tokenizer('simple', x'0000000000000000')", "fts3_tokenizer");
  ExpectRefused(db, "SELECT load_extension('/nowhere/x.so')", "load_extension");
  ExpectRefused(db, "VACUUM", "VACUUM");
  ExpectRefused(db, "VACUUM INTO '" + (dir_ / "copy.sqlite").string() + "'", "VACUUM");
  ExpectRefused(db, "REINDEX", "REINDEX");
  ExpectRefused(db, "ANALYZE", "ANALYZE");
  ExpectRefused(db, "/* hidden */ DELETE FROM sites", "DELETE");
  ExpectRefused(db, "WITH x AS (SELECT 1) DELETE FROM sites", "DELETE FROM sites");
  ExpectRefused(db, "SELECT * FROM pragma_optimize", "pragma optimize");
  EXPECT_FALSE(std::filesystem::exists(attached));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "copy.sqlite"));

  EXPECT_EQ(RunReadOnlyQuery(db, "PRAGMA user_version").rows[0][0].text,
            std::to_string(BuiltinMigrations().back().version));
  EXPECT_FALSE(RunReadOnlyQuery(db, "PRAGMA table_info(frames)").rows.empty());
  EXPECT_FALSE(RunReadOnlyQuery(db, "SELECT name FROM pragma_table_info('frames')").rows.empty());
  EXPECT_EQ(RunReadOnlyQuery(db, "PRAGMA integrity_check").rows[0][0].text, "ok");
  EXPECT_EQ(RunReadOnlyQuery(db, "-- a comment\nWITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c "
                                 "WHERE x < 4) SELECT sum(x) FROM c").rows[0][0].text,
            "10");
  EXPECT_EQ(RunReadOnlyQuery(db, "VALUES (1), (2)").rows.size(), 2u);
  EXPECT_FALSE(RunReadOnlyQuery(db, "EXPLAIN SELECT * FROM sites").rows.empty());
}

TEST_F(StoreFileTest, AQueryLeavesAWritingConnectionAsItWas) {
  Store store(path_);
  RunReadOnlyQuery(store.db(), "SELECT count(*) FROM sites");
  ExpectRefused(store.db(), "BEGIN", "BEGIN");
  store.InsertRover("after-a-query");  // query_only and the authorizer are gone
  Transaction transaction(store.db());
  transaction.Commit();
  EXPECT_TRUE(store.FindRover("after-a-query"));
}

}  // namespace
}  // namespace rovernav::store
