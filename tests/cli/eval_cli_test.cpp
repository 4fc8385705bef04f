// The eval and export subcommands on a simulated tiny traverse (about 2 m), as a user runs them:
// segment keys of `eval vo`, another scene's truth refused by `eval hazard`, empty recall bins,
// and the --out checks of `export elevation`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rovernav_binary.h"
#include "common/shared_scene.h"
#include "common/test_traverse.h"

namespace rovernav {
namespace {

namespace fs = std::filesystem;
using rovernav::testing::RunCommand;

using rovernav::testing::kBinary;

// stderr without the progress lines of long stages.
std::vector<std::string> MessageLines(const std::string& err) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < err.size()) {
    std::size_t end = err.find('\n', start);
    if (end == std::string::npos) end = err.size();
    const std::string line = err.substr(start, end - start);
    const auto colon = line.rfind(": ");
    const bool progress = colon != std::string::npos && line.rfind("rovernav ", 0) != 0 &&
                          line.find_first_not_of("0123456789/", colon + 2) == std::string::npos;
    if (!progress) lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

class EvalCliTest : public ::testing::Test {
 protected:
  // Scene "scene" (ctest's tiny_no_orbital, seed 1) ingested, with VO, hazard and two mapped
  // frames; scene "other" (tiny_seed3) read for its truth folder only.
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("eval-cli"));
    store_ = new std::string((*dir_ / "store.sqlite").string());
    const auto scene = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny_no_orbital", *dir_ / "scene");
    ASSERT_EQ(scene.simulation.exit_code, 0) << scene.simulation.err;
    const auto other = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny_seed3", *dir_ / "other");
    ASSERT_EQ(other.simulation.exit_code, 0) << other.simulation.err;
    scene_ = new fs::path(scene.dir);
    other_ = new fs::path(other.dir);
    for (const std::string& step :
         {"ingest '" + (*scene_ / "traverse").string() + "'", std::string("vo"),
          std::string("hazard --pose truth"), std::string("map --pose truth --frames 0 1")}) {
      const auto result = Run(step);
      ASSERT_EQ(result.exit_code, 0) << step << ": " << result.err;
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete store_;
    delete scene_;
    delete other_;
  }
  static testing::CommandResult Run(const std::string& args) {
    return RunCommand(kBinary + " --store '" + *store_ + "' " + args);
  }
  static fs::path* dir_;
  static std::string* store_;
  static fs::path* scene_;
  static fs::path* other_;
};
fs::path* EvalCliTest::dir_ = nullptr;
std::string* EvalCliTest::store_ = nullptr;
fs::path* EvalCliTest::scene_ = nullptr;
fs::path* EvalCliTest::other_ = nullptr;

// On a 2 m traverse the 10/20/50 % segments are 0.2, 0.4 and 1 m: "%.0f" keyed them "0", "0", "1",
// so two collided and the keys named the wrong lengths.
TEST_F(EvalCliTest, VoSegmentKeysAreTheDistinctLengths) {
  const auto eval = Run("eval vo --json");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  const auto e = nlohmann::json::parse(eval.out);
  const double distance_m = e.at("distance_m").get<double>();
  ASSERT_GT(distance_m, 0.5);
  ASSERT_LT(distance_m, 100.0) << "the segments are shares of a short traverse";
  const auto& segments = e.at("segment_error_pct");
  ASSERT_EQ(segments.size(), 3u) << segments.dump();
  std::vector<double> keys;
  for (const auto& [key, value] : segments.items()) keys.push_back(std::stod(key));
  std::sort(keys.begin(), keys.end());
  const double shares[3] = {0.1, 0.2, 0.5};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(keys[i], shares[i] * distance_m, 5e-3 * shares[i] * distance_m)
        << segments.dump();  // 3 digits
  }
  const auto table = Run("eval vo");
  ASSERT_EQ(table.exit_code, 0);
  for (const auto& [key, value] : segments.items()) {
    EXPECT_NE(
        table.out.find("segment " + std::string(6 - std::min<std::size_t>(6, key.size()), ' ') + key + " m"),
        std::string::npos)
        << table.out;
  }
}

// eval hazard scored another scene's rocks and exited 0; like eval roi and eval map it refuses.
TEST_F(EvalCliTest, HazardRefusesAnotherScenesTruth) {
  const std::string other = (*other_ / "truth").string();
  const auto refused = Run("eval hazard --truth '" + other + "'");
  EXPECT_EQ(refused.exit_code, 1);
  const std::vector<std::string> lines = MessageLines(refused.err);
  ASSERT_EQ(lines.size(), 1u) << refused.err;
  EXPECT_EQ(lines[0].rfind("rovernav eval hazard: " + other + "/truth.json: not the truth of traverse", 0),
            0u)
      << lines[0];
  EXPECT_TRUE(refused.out.empty()) << refused.out;
  const auto own = Run("eval hazard --json --truth '" + (*scene_ / "truth").string() + "'");
  EXPECT_EQ(own.exit_code, 0) << own.err;
}

// A recall bin without truth objects has no recall: "n/a (0 of 0)" and JSON null, not 0.
TEST_F(EvalCliTest, EmptyRecallBinsHaveNoRecall) {
  const std::string truth = (*scene_ / "truth").string();
  // No rock of the tiny scene is 5 m tall: every bin is empty.
  const auto json = Run("eval hazard --json --height-threshold-m 5 --truth '" + truth + "'");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto e = nlohmann::json::parse(json.out);
  ASSERT_EQ(e.at("recall_by_height_m").size(), 3u);
  for (const auto& bin : e.at("recall_by_height_m")) {
    EXPECT_EQ(bin.at("truth"), 0);
    EXPECT_TRUE(bin.at("recall").is_null()) << bin.dump();
  }
  const auto table = Run("eval hazard --height-threshold-m 5 --truth '" + truth + "'");
  ASSERT_EQ(table.exit_code, 0);
  EXPECT_NE(table.out.find("recall of rocks 5.00-5.05 m: n/a (0 of 0)"), std::string::npos) << table.out;
  EXPECT_EQ(table.out.find("0.000 (0 of 0)"), std::string::npos) << table.out;
  // Bins with rocks keep their recall.
  const auto normal = nlohmann::json::parse(Run("eval hazard --json --truth '" + truth + "'").out);
  int non_empty = 0;
  for (const auto& bin : normal.at("recall_by_height_m")) {
    if (bin.at("truth").get<int>() == 0) continue;
    ++non_empty;
    EXPECT_NEAR(bin.at("recall").get<double>(), bin.at("found").get<double>() / bin.at("truth").get<double>(),
                1e-12);
  }
  EXPECT_GT(non_empty, 0);
}

// export elevation --out: a missing folder is refused, not created; a name that is not .tif/.tiff
// is refused, not written as a TIFF under that name.
TEST_F(EvalCliTest, ExportElevationChecksItsOutPath) {
  const fs::path missing = *dir_ / "missing" / "dir";
  auto expect_refused = [&](const fs::path& out, const std::string& fragment) {
    const auto result = Run("export elevation --out '" + out.string() + "'");
    EXPECT_EQ(result.exit_code, 1) << out;
    const std::vector<std::string> lines = MessageLines(result.err);
    ASSERT_EQ(lines.size(), 1u) << result.err;
    EXPECT_EQ(lines[0], "rovernav export elevation: " + out.string() + ": " + fragment);
    EXPECT_FALSE(fs::exists(out));
  };
  expect_refused(missing / "e.tif", "no such directory " + missing.string());
  EXPECT_FALSE(fs::exists(*dir_ / "missing")) << "no folder created";
  expect_refused(*dir_ / "e.png", "not a GeoTIFF name (--out FILE.tif or FILE.tiff)");
  expect_refused(*dir_ / "e", "not a GeoTIFF name (--out FILE.tif or FILE.tiff)");
  for (const char* name : {"e.tif", "e.TIFF"}) {
    const auto written = Run("export elevation --out '" + (*dir_ / name).string() + "'");
    EXPECT_EQ(written.exit_code, 0) << written.err;
    EXPECT_TRUE(fs::is_regular_file(*dir_ / name)) << name;
  }
}

}  // namespace
}  // namespace rovernav
