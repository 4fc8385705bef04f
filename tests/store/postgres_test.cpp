// The PostgreSQL back end (issue 32 items 1 and 3) against a throwaway PostGIS server that each
// suite starts itself (tests/common/postgres_server.h): the two dialects' schemas, the chain on
// SQLite and on PostgreSQL giving the same rows, `sql` read-only, eight concurrent writers, a
// killed writer re-run, the one-line errors of bad URLs and databases, the PostGIS geometry.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "common/postgres_server.h"
#include "common/shared_scene.h"
#include "common/slurm_cluster.h"
#include "common/test_traverse.h"
#include "core/error.h"
#include "store/migrations.h"
#include "store/query.h"
#include "store/store.h"
#include "store/writer_lock.h"

namespace rovernav {
namespace {

namespace fs = std::filesystem;
using rovernav::testing::CommandResult;
using rovernav::testing::PostgresServer;
using rovernav::testing::ReadTextOrEmpty;
using rovernav::testing::RunCommand;
using rovernav::testing::ShellQuoted;

const std::string kBinary = ROVERNAV_BINARY;

std::size_t Lines(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// The PostgreSQL-only columns: PostGIS geometry beside the SQLite schema's columns.
const std::set<std::string> kPostgisColumns = {"orbital_tiles.footprint", "orbital_rois.geom", "landmarks_geo.geom",
                                               "poses_geo.geom"};

// relation -> column -> declared type, of a SQLite store.
std::map<std::string, std::map<std::string, std::string>> SqliteColumns(store::Database& db, const std::string& type) {
  std::map<std::string, std::map<std::string, std::string>> relations;
  const auto names = store::RunReadOnlyQuery(db, "SELECT name FROM sqlite_master WHERE type = '" + type + "'");
  for (const auto& name : names.rows) {
    const auto columns = store::RunReadOnlyQuery(db, "SELECT name, type FROM pragma_table_info('" + name[0].text + "')");
    for (const auto& column : columns.rows) relations[Lower(name[0].text)][Lower(column[0].text)] = column[1].text;
  }
  return relations;
}

// relation -> column -> data type, of a PostgreSQL store (tables or views), PostGIS's own left out.
std::map<std::string, std::map<std::string, std::string>> PostgresColumns(store::Database& db, const std::string& type) {
  std::map<std::string, std::map<std::string, std::string>> relations;
  const auto columns = store::RunReadOnlyQuery(
      db, "SELECT c.table_name, c.column_name, c.data_type FROM information_schema.columns c "
          "JOIN information_schema.tables t ON t.table_name = c.table_name AND t.table_schema = c.table_schema "
          "WHERE c.table_schema = current_schema() AND t.table_type = '" + type + "' "
          "AND c.table_name NOT IN ('spatial_ref_sys', 'geometry_columns', 'geography_columns')");
  for (const auto& row : columns.rows) relations[row[0].text][row[1].text] = row[2].text;
  return relations;
}

// Whether PostgreSQL's type holds what SQLite's declared type holds.
bool Compatible(const std::string& sqlite_type, const std::string& postgres_type) {
  static const std::map<std::string, std::set<std::string>> kCompatible = {
      {"INTEGER", {"bigint", "integer"}}, {"REAL", {"double precision"}}, {"TEXT", {"text"}}, {"BLOB", {"bytea"}}};
  const auto it = kCompatible.find(sqlite_type);
  return it != kCompatible.end() && it->second.count(postgres_type) > 0;
}

class PostgresTest : public ::testing::Test {
 protected:
  static void StartServer() { server_ = new PostgresServer(); }
  static void StopServer() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override {
    if (!server_->available()) GTEST_SKIP() << server_->missing();
  }
  static std::string NewDatabase(const std::string& name, bool postgis = true) {
    return server_->CreateDatabase(name, postgis);
  }
  static inline PostgresServer* server_ = nullptr;
};

// ---- The schema of both dialects, the back end through the Store API ----

class PostgresDialectTest : public PostgresTest {
 protected:
  static void SetUpTestSuite() { StartServer(); }
  static void TearDownTestSuite() { StopServer(); }
};

TEST_F(PostgresDialectTest, BothDialectsHaveTheSameTablesColumnsAndViews) {
  const fs::path dir = rovernav::testing::MakeScratchDir("pg-dialects");
  const std::string sqlite_path = (dir / "s.sqlite").string();
  store::Store sqlite(sqlite_path);
  store::Store postgres(NewDatabase("dialects"));
  EXPECT_EQ(sqlite.schema_version(), postgres.schema_version());
  EXPECT_EQ(postgres.schema_version(), store::BuiltinPostgresMigrations().back().version);

  auto sqlite_tables = SqliteColumns(sqlite.db(), "table");
  auto postgres_tables = PostgresColumns(postgres.db(), "BASE TABLE");
  ASSERT_GT(sqlite_tables.size(), 20u);
  std::set<std::string> sqlite_names, postgres_names;
  for (const auto& [table, columns] : sqlite_tables) sqlite_names.insert(table);
  for (const auto& [table, columns] : postgres_tables) postgres_names.insert(table);
  EXPECT_EQ(sqlite_names, postgres_names);
  for (const auto& [table, columns] : sqlite_tables) {
    for (const auto& [column, type] : columns) {
      const auto it = postgres_tables[table].find(column);
      if (it == postgres_tables[table].end()) {
        ADD_FAILURE() << table << "." << column << " is missing on PostgreSQL";
        continue;
      }
      EXPECT_TRUE(Compatible(type, it->second)) << table << "." << column << ": SQLite " << type << ", PostgreSQL " << it->second;
    }
    for (const auto& [column, type] : postgres_tables[table]) {
      if (!columns.count(column)) {
        EXPECT_TRUE(kPostgisColumns.count(table + "." + column)) << table << "." << column << " only on PostgreSQL";
      }
    }
  }

  auto sqlite_views = SqliteColumns(sqlite.db(), "view");
  auto postgres_views = PostgresColumns(postgres.db(), "VIEW");
  ASSERT_GE(sqlite_views.size(), 4u);
  for (const auto& [view, columns] : sqlite_views) {
    ASSERT_TRUE(postgres_views.count(view)) << "view " << view << " is missing on PostgreSQL";
    std::set<std::string> s, p;
    for (const auto& [column, type] : columns) s.insert(column);
    for (const auto& [column, type] : postgres_views[view]) {
      if (!kPostgisColumns.count(view + "." + column)) p.insert(column);
    }
    EXPECT_EQ(s, p) << "view " << view;
  }
  EXPECT_EQ(sqlite_views.size(), postgres_views.size());
  fs::remove_all(dir);
}

TEST_F(PostgresDialectTest, ValuesRoundTripThroughTheStoreApi) {
  store::Store s(NewDatabase("roundtrip"));
  store::SiteRecord site;
  site.name = "Jezero 'quoted' ?";
  site.body = "Mars";
  site.a_m = 3396190.0;
  site.inv_f = 169.8944472236118;
  site.origin_lat_deg = 18.4446;
  site.origin_lon_deg = 77.4509;
  site.origin_height_m = -2569.123456789012;
  const store::SiteId id = s.InsertSite(site);
  EXPECT_EQ(id.value, 1);
  const store::SiteRecord back = s.GetSite(id);
  EXPECT_EQ(back.name, site.name);
  EXPECT_EQ(back.inv_f, site.inv_f);  // exact: reals round-trip through text with 17 digits
  EXPECT_EQ(back.origin_height_m, site.origin_height_m);
  store::SiteRecord second = site;
  second.name = "second";
  EXPECT_EQ(s.InsertSite(second).value, 2);

  // A '?' inside a literal is not a parameter; blobs (with NUL bytes, and empty) stay bytes.
  auto q = s.db().Cached("SELECT '?' || ?");
  q->Bind(1, "x");
  ASSERT_TRUE(q->Step());
  EXPECT_EQ(q->Text(0), "?x");
  s.db().Exec("CREATE TEMP TABLE blobs (n INTEGER, b BYTEA)");
  const std::vector<std::uint8_t> bytes = {0, 1, 0xff, 0, 'x'};
  s.db().Cached("INSERT INTO blobs VALUES (1, ?)")->Bind(1, std::span<const std::uint8_t>(bytes)).Run();
  s.db().Cached("INSERT INTO blobs VALUES (2, ?)")->Bind(1, std::span<const std::uint8_t>()).Run();
  EXPECT_EQ(s.db().Changes(), 1);
  auto b = s.db().Cached("SELECT b FROM blobs ORDER BY n");
  ASSERT_TRUE(b->Step());
  EXPECT_EQ(b->Blob(0), bytes);
  EXPECT_EQ(b->TypeName(0), "BLOB");
  ASSERT_TRUE(b->Step());
  EXPECT_FALSE(b->IsNull(0));
  EXPECT_TRUE(b->Blob(0).empty());
  // A writer's blobs are compressed with lz4, not pglz (which spent the server's CPU on them).
  auto setting = s.db().Cached("SELECT current_setting('default_toast_compression')");
  ASSERT_TRUE(setting->Step());
  EXPECT_EQ(setting->Text(0), "lz4");
  const std::vector<std::uint8_t> compressible(1 << 16, 7);
  s.db().Cached("INSERT INTO blobs VALUES (3, ?)")->Bind(1, std::span<const std::uint8_t>(compressible)).Run();
  auto method = s.db().Cached("SELECT pg_column_compression(b), length(b) FROM blobs WHERE n = 3");
  ASSERT_TRUE(method->Step());
  EXPECT_EQ(method->Text(0), "lz4");
  EXPECT_EQ(method->Int(1), 1 << 16);

  // A broken constraint: one line naming the store, and the transaction rolled back.
  {
    store::Transaction t(s.db());
    s.InsertRover("curiosity");
    EXPECT_THROW(s.InsertRover("curiosity"), StoreError);
  }
  EXPECT_FALSE(s.FindRover("curiosity"));
  // The rolled-back keys are given again, as SQLite gives the next rowid.
  EXPECT_EQ(s.InsertRover("opportunity").value, 1);
  try {
    s.InsertSite(site);
    ADD_FAILURE() << "a second site of the same name was stored";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("a write broke a constraint of the store"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST_F(PostgresDialectTest, EightConcurrentWritersLoseNoRow) {
  // Eight threads, each with its own Store (connection), open at once: their transactions take turns.
  const std::string url = NewDatabase("concurrent");
  { store::Store create(url); }
  constexpr int kWriters = 8, kRows = 25;
  std::vector<std::thread> writers;
  std::vector<std::string> errors(kWriters);
  for (int w = 0; w < kWriters; ++w) {
    writers.emplace_back([&, w] {
      try {
        store::Store s(url);
        for (int i = 0; i < kRows; ++i) {
          store::Transaction t(s.db());
          s.InsertRover("rover-" + std::to_string(w) + "-" + std::to_string(i));
          t.Commit();
        }
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(w)] = e.what();
      }
    });
  }
  for (std::thread& t : writers) t.join();
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  store::Store s(url, store::OpenMode::kReadOnly);
  const auto count = store::RunReadOnlyQuery(s.db(), "SELECT count(*), count(DISTINCT rover_id), max(rover_id) FROM rovers");
  EXPECT_EQ(count.rows[0][0].text, std::to_string(kWriters * kRows));
  EXPECT_EQ(count.rows[0][1].text, std::to_string(kWriters * kRows));
}

TEST_F(PostgresDialectTest, WritersRunSideBySideAndTheirTransactionsTakeTurns) {
  const std::string url = NewDatabase("side");
  store::Store first(url);
  store::Store second(url);  // opens at once: writers share the store
  std::atomic<bool> first_committed = false, second_began_early = false;
  std::optional<store::Transaction> t1(std::in_place, first.db());
  first.InsertRover("first");
  std::thread other([&] {
    store::Transaction t2(second.db());  // waits for the first transaction
    second_began_early = !first_committed.load();
    second.InsertRover("second");
    t2.Commit();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  first_committed = true;
  t1->Commit();
  t1.reset();
  other.join();
  EXPECT_FALSE(second_began_early) << "a second write transaction began while the first was open";
  EXPECT_TRUE(first.FindRover("second"));
}

TEST_F(PostgresDialectTest, AStoreBeingMigratedNamesItsWriterAndGivesUp) {
  const std::string url = NewDatabase("busy");
  { store::Store create(url); }
  // A Database opened read-write and not (yet) past the migrations holds the writer lock exclusive.
  store::Database migrating(url, store::OpenMode::kReadWrite);
  setenv("ROVERNAV_STORE_WAIT_S", "0.3", 1);
  try {
    store::Store second(url);
    ADD_FAILURE() << "a writer opened a store that another was migrating";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("store is being written by server process"), std::string::npos) << what;
    EXPECT_NE(what.find("gave up after waiting 0.3 s"), std::string::npos) << what;
  }
  unsetenv("ROVERNAV_STORE_WAIT_S");
  const auto writer = store::CurrentWriter(url);
  ASSERT_TRUE(writer);
  EXPECT_NE(writer->find("rovernav pid " + std::to_string(getpid())), std::string::npos) << *writer;
  // Readers never wait.
  store::Store reader(url, store::OpenMode::kReadOnly);
  EXPECT_EQ(reader.ListSites().size(), 0u);
}

// ---- Through the binary ----

// Every row of the tables named, as text, in primary-key order; reals compared apart (RowValues).
struct TableRows {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // "I:..." integers, "R:..." reals (17 digits), "T:..." text, "B:" hex, "NULL"
};

// Columns that hold the time of a run or a wall-clock duration: they differ between any two runs.
const std::set<std::string> kVolatile = {"ingested_at", "created_at", "applied_at", "seconds", "association_s", "solve_s"};

TableRows ReadTable(store::Database& db, store::Database& schema, const std::string& table) {
  TableRows t;
  std::vector<std::string> keys;
  for (const auto& c : store::RunReadOnlyQuery(schema, "SELECT name, pk FROM pragma_table_info('" + table + "') ORDER BY cid").rows) {
    if (kVolatile.count(c[0].text)) continue;
    if (table == "stage_runs" && c[0].text == "run_id") continue;  // a killed run's id is spent on PostgreSQL
    t.columns.push_back(c[0].text);
    if (c[1].text != "0") keys.push_back(c[0].text);
  }
  std::string select;
  for (const std::string& c : t.columns) select += (select.empty() ? "" : ", ") + c;
  std::string order;
  for (const std::string& k : keys) order += (order.empty() ? "" : ", ") + k;
  auto s = db.Cached("SELECT " + select + " FROM " + table + (order.empty() ? "" : " ORDER BY " + order));
  while (s->Step()) {
    std::vector<std::string> row;
    for (int c = 0; c < static_cast<int>(t.columns.size()); ++c) {
      const std::string type = s->TypeName(c);
      if (type == "NULL") {
        row.push_back("NULL");
      } else if (type == "INTEGER") {
        row.push_back("I:" + std::to_string(s->Int(c)));
      } else if (type == "REAL") {
        char buffer[40];
        std::snprintf(buffer, sizeof buffer, "R:%.17g", s->Double(c));
        row.push_back(buffer);
      } else if (type == "BLOB") {
        static const char* kHex = "0123456789abcdef";
        std::string hex = "B:";
        for (std::uint8_t b : s->Blob(c)) hex += std::string{kHex[b >> 4], kHex[b & 15]};
        row.push_back(hex);
      } else {
        row.push_back("T:" + s->Text(c));
      }
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

// The same rows: integers, text and blobs exact, reals within 1e-9 relative (a REAL column that
// holds an integral value reads as INTEGER on SQLite and REAL on PostgreSQL: numbers compare as numbers).
void ExpectSameRows(const TableRows& a, const TableRows& b, const std::string& table, double relative_tolerance = 1e-9) {
  ASSERT_EQ(a.rows.size(), b.rows.size()) << table;
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    for (std::size_t c = 0; c < a.columns.size(); ++c) {
      const std::string& x = a.rows[r][c];
      const std::string& y = b.rows[r][c];
      const bool numbers = (x[0] == 'I' || x[0] == 'R') && (y[0] == 'I' || y[0] == 'R') && x[1] == ':' && y[1] == ':';
      if (numbers) {
        const double u = std::stod(x.substr(2)), v = std::stod(y.substr(2));
        EXPECT_LE(std::abs(u - v), relative_tolerance * std::max({1.0, std::abs(u), std::abs(v)}))
            << table << " row " << r << " " << a.columns[c] << ": " << x << " vs " << y;
      } else {
        EXPECT_EQ(x.substr(0, 200), y.substr(0, 200)) << table << " row " << r << " " << a.columns[c];
        EXPECT_EQ(x == y, true) << table << " row " << r << " " << a.columns[c];
      }
    }
  }
}

std::vector<std::string> TablesOf(store::Database& schema) {
  std::vector<std::string> tables;
  for (const auto& row : store::RunReadOnlyQuery(schema, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name").rows) {
    if (row[0].text != "schema_migrations") tables.push_back(row[0].text);
  }
  return tables;
}

using Child = rovernav::testing::BackgroundCommand;

// The chain of stages the kill harness runs, on a SQLite store and on a PostgreSQL store.
const std::vector<std::string> kChain = {"ingest SCENE/traverse --batch-frames 3",
                                         "ingest-orbital SCENE/orbital/ortho.tif --dem SCENE/orbital/dem.tif",
                                         "vo",
                                         "map --frames 0 1",
                                         "hazard",
                                         "roi --tile 2 --train-from SCENE",
                                         "roi --traverse tiny-s1 --rig locam",
                                         "localize --tile 2",
                                         "replay --sol 1",
                                         // Re-runs find their results stored under the same configuration.
                                         "vo",
                                         "hazard"};

class PostgresCliTest : public PostgresTest {
 protected:
  static void SetUpTestSuite() {
    StartServer();
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("pg-cli"));
    if (!server_->available()) return;
    const auto scene = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny", *dir_ / "scene");
    ASSERT_EQ(scene.simulation.exit_code, 0) << scene.simulation.err;
    scene_ = new fs::path(scene.dir);
    sqlite_ = new std::string((*dir_ / "chain.sqlite").string());
    postgres_ = new std::string(NewDatabase("chain"));
    for (const std::string* store : {sqlite_, postgres_}) {
      for (const std::string& stage : kChain) {
        const auto result = RunCommand(Command(*store, stage));
        ASSERT_EQ(result.exit_code, 0) << *store << ": " << stage << ": " << result.err;
      }
    }
  }
  static void TearDownTestSuite() {
    StopServer();
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
    delete sqlite_;
    delete postgres_;
  }
  static std::string Command(const std::string& store, std::string args) {
    for (std::size_t at = args.find("SCENE"); at != std::string::npos; at = args.find("SCENE")) {
      args.replace(at, 5, scene_->string());
    }
    return kBinary + " --store " + ShellQuoted(store) + " " + args;
  }
  static CommandResult Run(const std::string& store, const std::string& args) { return RunCommand(Command(store, args)); }

  static inline fs::path* dir_ = nullptr;
  static inline fs::path* scene_ = nullptr;
  static inline std::string* sqlite_ = nullptr;
  static inline std::string* postgres_ = nullptr;
};

TEST_F(PostgresCliTest, TheChainGivesTheSameRowsOnSqliteAndPostgres) {
  store::Database schema(*sqlite_, store::OpenMode::kReadOnly);
  store::Database postgres(*postgres_, store::OpenMode::kReadOnly);
  const std::vector<std::string> tables = TablesOf(schema);
  std::size_t rows = 0;
  std::set<std::string> filled;
  for (const std::string& table : tables) {
    const TableRows a = ReadTable(schema, schema, table);
    const TableRows b = ReadTable(postgres, schema, table);
    ExpectSameRows(a, b, table);
    rows += a.rows.size();
    if (!a.rows.empty()) filled.insert(table);
  }
  // Every stage of the chain wrote: the comparison covers their tables.
  for (const char* table : {"frames", "frame_images", "orbital_tiles", "vo_frames", "workload_counters", "map_frames",
                            "elevation_maps", "hazard_frames", "hazard_candidates", "roi_models", "orbital_rois",
                            "rover_rois", "landmarks", "localization_runs", "stage_runs", "replay_runs", "replay_steps"}) {
    EXPECT_TRUE(filled.count(table)) << table << " is empty after the chain";
  }
  EXPECT_GT(rows, 200u);
  // info and eval read both alike.
  const auto info_sqlite = Run(*sqlite_, "info");
  const auto info_postgres = Run(*postgres_, "info");
  ASSERT_EQ(info_postgres.exit_code, 0) << info_postgres.err;
  EXPECT_NE(info_postgres.out.find("tiny-s1"), std::string::npos) << info_postgres.out;
  const std::string truth = " --truth " + ShellQuoted((*scene_ / "truth").string());
  for (const std::string& eval : std::vector<std::string>{"eval vo --json", "eval hazard --json" + truth, "eval roi --json" + truth}) {
    const auto on_sqlite = Run(*sqlite_, eval);
    const auto on_postgres = Run(*postgres_, eval);
    EXPECT_EQ(on_sqlite.exit_code, 0) << eval << ": " << on_sqlite.err;
    EXPECT_EQ(on_postgres.exit_code, 0) << eval << ": " << on_postgres.err;
    EXPECT_EQ(on_postgres.out, on_sqlite.out) << eval;
  }
  // The report reads every table it draws from.
  const auto report = Run(*postgres_, "report --out " + ShellQuoted((*dir_ / "report").string()));
  EXPECT_EQ(report.exit_code, 0) << report.err;
}

TEST_F(PostgresCliTest, TilesCrsIsInSpatialRefSysAndTheGeometryIsPlacedInIt) {
  store::Database db(*postgres_, store::OpenMode::kReadOnly);
  auto q = [&](const std::string& sql) { return store::RunReadOnlyQuery(db, sql).rows; };
  const auto srs = q("SELECT s.auth_name, s.auth_srid, s.srtext = t.crs_wkt, s.proj4text FROM spatial_ref_sys s "
                     "JOIN orbital_tiles t ON s.srid = 900000 + t.tile_id WHERE t.tile_id = 2");
  ASSERT_EQ(srs.size(), 1u);
  EXPECT_EQ(srs[0][0].text, "rovernav");
  EXPECT_EQ(srs[0][1].text, "2");
  EXPECT_EQ(srs[0][2].text, "1");  // srtext is the WKT GDAL read
  EXPECT_NE(srs[0][3].text.find("+proj=eqc"), std::string::npos) << srs[0][3].text;
  // The footprint: the raster's outline, 64 x 52 pixels of 0.25 m.
  const auto footprint = q("SELECT ST_SRID(footprint), ST_Area(footprint), width * height * pixel_scale_m * pixel_scale_m "
                           "FROM orbital_tiles WHERE tile_id = 2");
  EXPECT_EQ(footprint[0][0].text, "900002");
  EXPECT_NEAR(std::stod(footprint[0][1].text), std::stod(footprint[0][2].text), 1e-6);
  // Every ROI's centroid lies in its tile, and PROJ takes it back to the ROI's latitude and
  // longitude through the registered CRS.
  const auto rois = q("SELECT count(*), count(*) FILTER (WHERE ST_Within(r.geom, t.footprint)), "
                      "max(abs(ST_X(ST_Transform(r.geom, '+proj=longlat +R=3396190 +no_defs')) - r.lon_deg)), "
                      "max(abs(ST_Y(ST_Transform(r.geom, '+proj=longlat +R=3396190 +no_defs')) - r.lat_deg)) "
                      "FROM orbital_rois r JOIN orbital_tiles t USING (tile_id)");
  ASSERT_GT(std::stoi(rois[0][0].text), 0);
  EXPECT_EQ(rois[0][1].text, rois[0][0].text);
  EXPECT_LT(std::stod(rois[0][2].text), 1e-7);
  EXPECT_LT(std::stod(rois[0][3].text), 1e-7);
}

TEST_F(PostgresCliTest, StDWithinFindsLocalizedPosesAndLandmarksNearOrbitalRois) {
  // The tiny scene does not localize: a localized run is written here, in a transaction that is
  // rolled back, half a metre from an orbital ROI.
  store::Database db(*postgres_, store::OpenMode::kReadWrite);
  store::Transaction transaction(db);
  auto roi = db.Cached("SELECT roi_id, centroid_e_m, centroid_n_m FROM orbital_rois WHERE tile_id = 2 ORDER BY roi_id LIMIT 1");
  ASSERT_TRUE(roi->Step());
  const std::int64_t roi_id = roi->Int(0);
  const double e = roi->Double(1), n = roi->Double(2);
  db.Exec("INSERT INTO localization_runs (run_id, traverse_id, rig_id, tile_id, decision, reason, options, inputs, evidence, "
          "ceres_summary, n_ties, association_s, solve_s) VALUES (1000, 1, 1, 2, 'localized', '', '{}', '{}', '{}', '', 0, 0, 0)");
  db.Cached("INSERT INTO localized_poses VALUES (1000, 1, 0, 0, 0, 1, 0, 0, 0, '\\x00', 0.1, 0, 1, 0, 0, 0, ?, ?)")
      ->Bind(1, e + 0.3).Bind(2, n + 0.4).Run();
  db.Cached("INSERT INTO landmark_positions VALUES (1000, 1, 0, 0, 0, '\\x00', 0.1, 0, 0, 0, ?, ?)")->Bind(1, e).Bind(2, n).Run();
  auto near = [&](const std::string& view, double distance_m) {
    auto s = db.Cached("SELECT count(*) FROM " + view + " v JOIN orbital_rois r ON ST_DWithin(v.geom, r.geom, ?) "
                       "WHERE r.roi_id = ? AND ST_SRID(v.geom) = 900002");
    s->Bind(1, distance_m).Bind(2, roi_id);
    EXPECT_TRUE(s->Step());
    return s->Int(0);
  };
  EXPECT_EQ(near("poses_geo", 0.51), 1);
  EXPECT_EQ(near("poses_geo", 0.49), 0);
  EXPECT_EQ(near("landmarks_geo", 0.01), 1);
}

TEST_F(PostgresCliTest, SqlOnlyReads) {
  const auto count = Run(*postgres_, "sql --csv \"SELECT count(*) AS n FROM frames\"");
  ASSERT_EQ(count.exit_code, 0) << count.err;
  EXPECT_EQ(count.out, "n\n10\n");
  for (const char* sql : {"DELETE FROM frames", "DROP TABLE frames",
                                 "WITH gone AS (DELETE FROM frames RETURNING frame_id) SELECT count(*) FROM gone",
                                 "SELECT nextval(pg_get_serial_sequence('rovers', 'rover_id'))",
                                 "SELECT 1; DELETE FROM frames"}) {
    const auto refused = Run(*postgres_, "sql " + ShellQuoted(sql));
    EXPECT_EQ(refused.exit_code, 1) << sql << ": " << refused.out;
    EXPECT_EQ(Lines(refused.err), 1u) << sql << ": " << refused.err;
  }
  // Turning read-only off inside the statement does not outlive it.
  const auto set = Run(*postgres_, "sql \"SELECT set_config('default_transaction_read_only', 'off', false)\"");
  EXPECT_EQ(set.exit_code, 0) << set.err;
  const auto after = Run(*postgres_, "sql --csv \"SELECT count(*) AS n FROM frames\"");
  EXPECT_EQ(after.out, "n\n10\n");
}

TEST_F(PostgresCliTest, AKilledIngestReRunGivesTheRowsOfAnUninterruptedOne) {
  const std::string url = NewDatabase("killed");
  // Commits a frame at a time; killed once its second frame is committed, or soon after.
  Child ingest("exec " + Command(url, "ingest SCENE/traverse --batch-frames 1"), *dir_, "killed-ingest");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (ingest.Err().find("ingest frames: 2/10") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(ingest.pid(), SIGKILL);
  const int status = ingest.Wait().exit_code;
  ASSERT_EQ(status, -SIGKILL) << "ingest ended before it was killed: " << ingest.Err();
  {
    store::Store partial(url, store::OpenMode::kReadOnly);
    const auto frames = store::RunReadOnlyQuery(partial.db(), "SELECT count(*) FROM frames");
    EXPECT_LT(std::stoi(frames.rows[0][0].text), 10) << "the kill came after the last frame";
  }
  // The writer lock died with the process: the re-run does not wait for it.
  const auto rerun = RunCommand("ROVERNAV_STORE_WAIT_S=5 " + Command(url, "ingest SCENE/traverse --batch-frames 1"));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  store::Database schema(*sqlite_, store::OpenMode::kReadOnly);
  store::Database resumed(url, store::OpenMode::kReadOnly);
  store::Database uninterrupted(*postgres_, store::OpenMode::kReadOnly);
  for (const std::string table : {"sites", "rovers", "camera_rigs", "traverses", "frames", "frame_images"}) {
    ExpectSameRows(ReadTable(uninterrupted, schema, table), ReadTable(resumed, schema, table), table, 0.0);
  }
}

// Issue 32 item 3: a traverse of 3 sols processed by `rovernav batch` on PostGIS (a vo task of
// sols 1-2 killed a moment into its run by --local, then the plan re-submitted to a real Slurm
// array) gives the rows of the same stages run one after another on SQLite.
TEST_F(PostgresCliTest, ASlurmArrayOnPostgisGivesTheRowsOfSqliteAfterAKilledTask) {
  if (const std::string missing = testing::SlurmCluster::Missing(); !missing.empty()) GTEST_SKIP() << missing;
  const auto scene = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny_sols", *dir_ / "sols-scene");
  ASSERT_EQ(scene.simulation.exit_code, 0) << scene.simulation.err;
  const std::string traverse_dir = ShellQuoted((scene.dir / "traverse").string());
  const std::string reference = (*dir_ / "sols.sqlite").string();
  for (const std::string& stage : {"ingest " + traverse_dir, std::string("vo --sol 1-3"),
                                   std::string("map --sol 1 --frames 0 4 8"), std::string("map --sol 2 --frames 0 4 8"),
                                   std::string("map --sol 3 --frames 0 4 8")}) {
    const auto r = RunCommand(kBinary + " --store " + ShellQuoted(reference) + " " + stage);
    ASSERT_EQ(r.exit_code, 0) << stage << ": " << r.err;
  }
  const std::string url = NewDatabase("sols");
  ASSERT_EQ(RunCommand(kBinary + " --store " + ShellQuoted(url) + " ingest " + traverse_dir).exit_code, 0);
  const fs::path plan = *dir_ / "sols-plan.json";
  std::ofstream(plan) << nlohmann::json{
      {"store", url},
      {"stages",
       {{{"stage", "vo"}, {"per", "sol"}, {"sols_per_task", 2}},
        {{"stage", "map"}, {"per", "sol"}, {"after", {"vo"}}, {"args", {"--frames", "0", "4", "8"}}}}}}
                             .dump();

  // --local 1, its first task's stage killed once it has opened the store as a writer.
  Child batch(kBinary + " batch " + ShellQuoted(plan.string()) + " --local 1", *dir_, "sols-batch");
  const fs::path state = fs::path(plan.string() + ".d") / "tasks" / "0.json";
  long child = 0;
  for (int i = 0; i < 1500 && child == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      if (fs::exists(state)) child = nlohmann::json::parse(ReadTextOrEmpty(state)).value("child_pid", 0L);
    } catch (const nlohmann::json::exception&) {
    }
  }
  ASSERT_GT(child, 0) << "task 0 never started its stage";
  for (int i = 0; i < 5000 && !store::CurrentWriter(url); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(kill(static_cast<pid_t>(child), SIGKILL), 0) << "the stage had ended before the kill";
  EXPECT_EQ(batch.Wait().exit_code, 1) << batch.Out() << batch.Err();
  EXPECT_NE(ReadTextOrEmpty(state).find("\"exit_code\": 137"), std::string::npos) << ReadTextOrEmpty(state);

  // The rest through Slurm: the killed task, and the map tasks that waited for it.
  testing::SlurmCluster cluster(*dir_ / "sols-slurm");
  ASSERT_TRUE(cluster.up()) << cluster.error();
  const auto submit = RunCommand(kBinary + " batch " + ShellQuoted(plan.string()));
  ASSERT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  ASSERT_TRUE(cluster.WaitForEmptyQueue(300)) << "Slurm jobs still queued after 300 s";
  const auto status = RunCommand(kBinary + " batch --status " + ShellQuoted(plan.string()));
  ASSERT_NE(status.out.find("5 tasks: 5 done, 0 running, 0 queued, 0 failed, 0 to do"), std::string::npos)
      << status.out << status.err;
  EXPECT_NE(ReadTextOrEmpty(state).find("\"attempts\": 2"), std::string::npos) << ReadTextOrEmpty(state);

  store::Database schema(reference, store::OpenMode::kReadOnly);
  store::Database postgres(url, store::OpenMode::kReadOnly);
  for (const std::string table : {"frames", "frame_images", "vo_frames", "workload_counters", "map_frames",
                                  "elevation_maps"}) {
    const TableRows a = ReadTable(schema, schema, table);
    EXPECT_FALSE(a.rows.empty()) << table;
    ExpectSameRows(a, ReadTable(postgres, schema, table), table);
  }
  // One stage run per sol and stage, in the order the tasks happened to run: compared as sets.
  TableRows a = ReadTable(schema, schema, "stage_runs"), b = ReadTable(postgres, schema, "stage_runs");
  std::sort(a.rows.begin(), a.rows.end());
  std::sort(b.rows.begin(), b.rows.end());
  EXPECT_EQ(a.rows.size(), 6u);
  ExpectSameRows(a, b, "stage_runs");
}

// Mission products (../shared/data/mars-rover/vicar-rs: MSL and MER, CAHV to CAHVORE, detached
// and embedded labels) ingest into PostgreSQL as into SQLite: the same frames, products and models.
TEST_F(PostgresCliTest, PdsIngestGivesTheRowsOfSqlite) {
  const fs::path products = fs::path(ROVERNAV_SHARED_DATA) / "mars-rover" / "vicar-rs";
  if (!fs::exists(products)) GTEST_SKIP() << "../shared/data/mars-rover is absent on this machine";
  const std::string url = NewDatabase("pds");
  const std::string sqlite = (*dir_ / "pds.sqlite").string();
  for (const std::string* store : {&url, &sqlite}) {
    const auto r = Run(*store, "ingest --format pds " + ShellQuoted(products.string()));
    ASSERT_EQ(r.exit_code, 0) << *store << ": " << r.err;
  }
  store::Database schema(sqlite, store::OpenMode::kReadOnly);
  store::Database postgres(url, store::OpenMode::kReadOnly);
  for (const std::string table : {"sites", "rovers", "camera_rigs", "traverses", "frames", "frame_images",
                                  "frame_products"}) {
    const TableRows a = ReadTable(schema, schema, table);
    EXPECT_FALSE(a.rows.empty()) << table;
    ExpectSameRows(a, ReadTable(postgres, schema, table), table);
  }
  const std::string cameras = "sql --csv \"SELECT frame_id, eye, instrument, model_type, model_json FROM frame_cameras "
                              "ORDER BY frame_id, eye\"";
  const auto on_sqlite = Run(sqlite, cameras), on_postgres = Run(url, cameras);
  ASSERT_EQ(on_postgres.exit_code, 0) << on_postgres.err;
  EXPECT_GT(Lines(on_sqlite.out), 5u) << on_sqlite.out;
  EXPECT_EQ(on_postgres.out, on_sqlite.out);
}

TEST_F(PostgresCliTest, EightConcurrentIngestsLoseNoRow) {
  const std::string url = NewDatabase("eight");
  std::vector<std::unique_ptr<Child>> children;
  for (int i = 0; i < 8; ++i) {
    const fs::path traverse = *dir_ / ("t" + std::to_string(i));
    rovernav::testing::WriteTestTraverse(traverse, {.name = "t" + std::to_string(i), .frames = 3, .seed = 10u + static_cast<unsigned>(i)});
    children.push_back(std::make_unique<Child>("env ROVERNAV_STORE_WAIT_S=120 " + Command(url, "ingest " + ShellQuoted(traverse.string())),
                                               *dir_, "eight-" + std::to_string(i)));
  }
  for (auto& child : children) EXPECT_EQ(child->Wait().exit_code, 0) << child->Err();
  store::Store s(url, store::OpenMode::kReadOnly);
  const auto counts = store::RunReadOnlyQuery(
      s.db(), "SELECT (SELECT count(*) FROM traverses), (SELECT count(*) FROM frames), (SELECT count(*) FROM frame_images), "
              "(SELECT count(DISTINCT left_sha256) FROM frames)");
  EXPECT_EQ(counts.rows[0][0].text, "8");
  EXPECT_EQ(counts.rows[0][1].text, "24");
  EXPECT_EQ(counts.rows[0][2].text, "24");
  EXPECT_EQ(counts.rows[0][3].text, "24");
}

TEST_F(PostgresCliTest, BadUrlsAndDatabasesGetOneLine) {
  auto expect_one_line = [](const CommandResult& r, const std::string& what, const std::string& context) {
    EXPECT_EQ(r.exit_code, 1) << context << ": " << r.out << r.err;
    EXPECT_EQ(Lines(r.err), 1u) << context << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << context << ": " << r.err;
  };
  // No server there.
  const std::string nowhere = "postgresql:///rovernav?host=" + (*dir_ / "no-server").string() + "&user=postgres";
  expect_one_line(Run(nowhere, "info"), "cannot connect to the store", "no server");
  expect_one_line(Run(nowhere, "vo"), "cannot connect to the store", "no server");
  // A password in the URL never reaches the message.
  const auto secret = Run("postgresql://postgres:s3cret@/rovernav?host=" + (*dir_ / "no-server").string(), "info");
  expect_one_line(secret, "cannot connect to the store", "password");
  EXPECT_EQ(secret.err.find("s3cret"), std::string::npos) << secret.err;
  // No such database.
  expect_one_line(Run(server_->Url("absent"), "info"), "does not exist", "no database");
  // Someone else's database: refused, and left as it was.
  const std::string other = NewDatabase("other", false);
  server_->Psql("other", "CREATE TABLE accounts (id int); INSERT INTO accounts VALUES (1)");
  expect_one_line(Run(other, "info"), "not a rovernav store", "foreign database, info");
  expect_one_line(Run(other, "ingest " + ShellQuoted((*scene_ / "traverse").string())), "not a rovernav store", "foreign database, ingest");
  EXPECT_EQ(server_->Psql("other", "SELECT count(*) FROM information_schema.tables WHERE table_schema = 'public'"), "1\n");
  // A store of a newer schema.
  const std::string newer = NewDatabase("newer");
  { store::Store create(newer); }
  server_->Psql("newer", "INSERT INTO schema_migrations (version, name) VALUES (999, 'future')");
  expect_one_line(Run(newer, "vo"), "written by a newer rovernav", "newer store, vo");
  expect_one_line(Run(newer, "info"), "written by a newer rovernav", "newer store, info");
  // A bad statement in sql: one line, SQL error.
  expect_one_line(Run(*postgres_, "sql \"SELECT nope FROM frames\""), "SQL error", "bad sql");
}

}  // namespace
}  // namespace rovernav
