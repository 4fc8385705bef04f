// The stage commands' typed configuration as a user meets it (issue 26): at most 12 options in
// each stage's --help, --dump-config, --config merged over the defaults, and a bad file refused in
// one line naming the file and the key, with the store untouched.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/test_traverse.h"
#include "core/config_json.h"
#include "rovernav_binary.h"

namespace rovernav {
namespace config_cli {

namespace fs = std::filesystem;
using rovernav::testing::kBinary;
using rovernav::testing::RunCommand;

constexpr const char* kStages[] = {"vo", "map", "hazard", "roi", "localize"};

// Option lines of a CLI11 help text: those starting, after indentation, with '-'.
int CountOptions(const std::string& help) {
  std::istringstream lines(help);
  int count = 0;
  for (std::string line; std::getline(lines, line);) {
    const std::size_t first = line.find_first_not_of(' ');
    if (first != std::string::npos && first > 0 && line[first] == '-') ++count;
  }
  return count;
}

TEST(ConfigCliTest, EveryStageHelpListsAtMostTwelveOptions) {
  for (const char* stage : kStages) {
    const auto help = RunCommand(kBinary + " " + stage + " --help");
    ASSERT_EQ(help.exit_code, 0) << stage;
    const int options = CountOptions(help.out);
    EXPECT_LE(options, 12) << stage << ":\n" << help.out;
    EXPECT_GE(options, 5) << "the count must see the options: " << stage << ":\n" << help.out;
    EXPECT_NE(help.out.find("--config"), std::string::npos) << stage;
    EXPECT_NE(help.out.find("--dump-config"), std::string::npos) << stage;
  }
}

TEST(ConfigCliTest, DumpConfigPrintsTheResolvedConfigurationAndMergesAPartialFile) {
  const fs::path dir = rovernav::testing::MakeScratchDir("cli-config-dump");
  for (const char* stage : kStages) {
    const auto dump = RunCommand(kBinary + " --store '" + (dir / "never.sqlite").string() + "' " + stage + " --dump-config");
    ASSERT_EQ(dump.exit_code, 0) << stage << ": " << dump.err;
    const nlohmann::json j = nlohmann::json::parse(dump.out);
    EXPECT_TRUE(j.is_object() && !j.empty()) << stage;
    // The dump read back as a configuration gives itself.
    std::ofstream(dir / "dump.json") << dump.out;
    const auto again = RunCommand(kBinary + " " + stage + " --config '" + (dir / "dump.json").string() + "' --dump-config");
    ASSERT_EQ(again.exit_code, 0) << stage << ": " << again.err;
    EXPECT_EQ(nlohmann::json::parse(again.out), j) << stage;
  }
  EXPECT_FALSE(fs::exists(dir / "never.sqlite")) << "--dump-config does not open the store";

  const nlohmann::json defaults = nlohmann::json::parse(RunCommand(kBinary + " hazard --dump-config").out);
  std::ofstream(dir / "partial.json") << R"({"grid": {"height_threshold_m": 0.2}, "detector": {"matching": {"min_ncc": 0.6}}})";
  const auto merged = RunCommand(kBinary + " hazard --config '" + (dir / "partial.json").string() + "' --dump-config");
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  nlohmann::json expected = defaults;
  expected["grid"]["height_threshold_m"] = 0.2;
  expected["detector"]["matching"]["min_ncc"] = 0.6;
  EXPECT_EQ(nlohmann::json::parse(merged.out), expected) << "the file's keys over the defaults, nothing else";

  // A flag kept on the command line wins over the file: localize --lost.
  std::ofstream(dir / "found.json") << R"({"lost": false, "gate_m": 0.7})";
  const nlohmann::json lost = nlohmann::json::parse(
      RunCommand(kBinary + " localize --lost --config '" + (dir / "found.json").string() + "' --dump-config").out);
  EXPECT_EQ(lost["lost"], true);
  EXPECT_EQ(lost["gate_m"], 0.7);
  fs::remove_all(dir);
}

TEST(ConfigCliTest, BadConfigurationFilesExitOneNamingFileAndKeyStoreUntouched) {
  const fs::path dir = rovernav::testing::MakeScratchDir("cli-config-bad");
  const std::string store = (dir / "store.sqlite").string();
  rovernav::testing::WriteTestTraverse(dir / "t", {});
  ASSERT_EQ(RunCommand(kBinary + " --store '" + store + "' ingest '" + (dir / "t").string() + "'").exit_code, 0);
  const std::string before = rovernav::testing::StoreFingerprint(store);
  struct Case {
    const char* stage;
    const char* json;
    const char* message;
  };
  const Case cases[] = {
      {"vo", R"({"harris": {"treshold": 50}})", "harris.treshold: unknown key"},
      {"vo", R"({"harris": {"arithmetic": "double"}})", "harris.arithmetic: \"double\" is not one of fixed, float"},
      {"vo", R"({"max_depth_m": -3})", "max_depth_m: -3 is outside > 0"},
      {"map", R"({"num_planes": 1.5})", "num_planes: expected a whole number, not 1.5"},
      {"map", R"({"cost": "ssd"})", "cost: \"ssd\" is not one of zncc, sad"},
      {"hazard", R"({"grid": {"c_nd": 0.7}})", "grid.c_nd: 0.7 is outside [0, 0.5]"},
      {"hazard", R"({"detector": {"segmentation": {"intensity": {"t": "12"}}}})",
       "detector.segmentation.intensity.t: expected a number, not \"12\""},
      {"hazard", R"({"grid": 3})", "grid: expected an object, not 3"},
      {"roi --tile 1", R"({"orbital": {"train": {"feature_sets": ["grey+colour"]}}})",
       "orbital.train.feature_sets: 'grey+colour' is not a feature set"},
      {"roi --traverse t", R"({"rover": {"detector": {"num_disparities": 20}}})",
       "rover.detector.num_disparities: must be a multiple of 16"},
      {"localize --tile 1", R"({"gate_m": 0})", "gate_m: 0 is outside > 0"},
      {"localize --tile 1", R"({"no_such_key": 1})", "no_such_key: unknown key"},
      {"localize --tile 1", R"([1, 2])", "expected a JSON object"},
      {"localize --tile 1", R"({"gate_m": )", "not JSON"},
      {"localize --tile 1", R"({"gate_m": 1e99999})", "not JSON"},  // beyond a double: out_of_range, not parse_error
  };
  int index = 0;
  for (const Case& c : cases) {
    const fs::path file = dir / ("bad" + std::to_string(index++) + ".json");
    std::ofstream(file) << c.json;
    const auto r = RunCommand(kBinary + " --store '" + store + "' " + c.stage + " --config '" + file.string() + "'");
    EXPECT_EQ(r.exit_code, 1) << c.stage << " " << c.json;
    EXPECT_NE(r.err.find(file.string() + ": "), std::string::npos) << "names the file: " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  const auto missing = RunCommand(kBinary + " --store '" + store + "' vo --config '" + (dir / "absent.json").string() + "'");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("absent.json"), std::string::npos) << missing.err;
  EXPECT_EQ(rovernav::testing::StoreFingerprint(store), before);
  fs::remove_all(dir);
}

// Provenance (issue 26): a resume under another configuration is refused in one line naming the
// first differing key, the store unchanged; --restart recomputes; info lists the runs' hashes.
TEST(ConfigCliTest, AResumeUnderAnotherConfigurationIsRefusedAndInfoListsTheRuns) {
  const fs::path dir = rovernav::testing::MakeScratchDir("cli-config-resume");
  const std::string store = (dir / "store.sqlite").string();
  auto run = [&](const std::string& args) { return RunCommand(kBinary + " --store '" + store + "' " + args); };
  rovernav::testing::WriteTestTraverse(dir / "t", {});
  ASSERT_EQ(run("ingest '" + (dir / "t").string() + "'").exit_code, 0);
  const auto first = run("vo");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::ofstream(dir / "other.json") << R"({"harris": {"threshold": 50}})";
  const std::string before = rovernav::testing::StoreFingerprint(store);
  const auto refused = run("vo --config '" + (dir / "other.json").string() + "'");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("vo of traverse 'test-traverse', rig 'locam' was stored under another configuration"),
            std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("first differing key: harris.threshold, stored 100.0, now 50.0"), std::string::npos)
      << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_EQ(rovernav::testing::StoreFingerprint(store), before) << "the refusal writes nothing";
  const auto restarted = run("vo --restart --config '" + (dir / "other.json").string() + "'");
  ASSERT_EQ(restarted.exit_code, 0) << restarted.err;

  const auto info = run("info");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("stage runs: 2"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("vo run 1: traverse test-traverse rig locam, config "), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("(restart), rovernav 0."), std::string::npos) << info.out;
  const auto hashes = run("sql --csv 'SELECT config_sha256, length(config_json) > 100, length(git_commit) > 0 FROM stage_runs ORDER BY run_id'");
  ASSERT_EQ(hashes.exit_code, 0) << hashes.err;
  std::istringstream rows(hashes.out);
  std::string header, one, two;
  std::getline(rows, header);
  std::getline(rows, one);
  std::getline(rows, two);
  EXPECT_EQ(one.size(), 64u + 4) << hashes.out;
  EXPECT_NE(one.substr(0, 64), two.substr(0, 64)) << "another configuration, another hash";
  EXPECT_NE(info.out.find(one.substr(0, 12)), std::string::npos) << info.out;
  fs::remove_all(dir);
}

// Sensor profiles and the one rig rule (issue 26 items 2 and 5): a manifest names a rig's profile
// and the primary rig; stages default to the primary rig and resolve defaults, then the rig's
// profile, then --config. A profile or primary rig that does not exist is refused at ingest in one
// line naming the manifest and the key, with the store unchanged.
TEST(ConfigCliTest, TheRigsProfileAppliesUnderTheConfigurationAndStagesDefaultToThePrimaryRig) {
  const fs::path dir = rovernav::testing::MakeScratchDir("cli-config-profile");
  const std::string store = (dir / "store.sqlite").string();
  auto run = [&](const std::string& args) { return RunCommand(kBinary + " --store '" + store + "' " + args); };
  rovernav::testing::WriteTestTraverse(dir / "first", {.name = "first"});
  ASSERT_EQ(run("ingest '" + (dir / "first").string() + "'").exit_code, 0);
  const std::string before = rovernav::testing::StoreFingerprint(store);

  rovernav::testing::WriteTestTraverse(dir / "t", {.name = "second", .two_rigs = true});
  const fs::path manifest_path = dir / "t" / "traverse.json";
  nlohmann::json manifest;
  std::ifstream(manifest_path) >> manifest;
  ASSERT_EQ(manifest["rigs"][1]["name"], "navcam");
  auto write = [&](const nlohmann::json& m) { std::ofstream(manifest_path) << m.dump(1); };
  struct Bad {
    std::function<void(nlohmann::json&)> edit;
    const char* message;
  };
  const Bad bad[] = {
      {[](nlohmann::json& m) { m["rigs"][1]["profile"] = "no-such-sensor"; },
       "rigs[1].profile: no sensor profile named 'no-such-sensor' (shipped: hazcam, kitti)"},
      {[](nlohmann::json& m) { m["rigs"][0]["profile"] = 3; }, "rigs[0].profile: expected a non-empty string"},
      {[](nlohmann::json& m) { m["primary_rig"] = "hazcam"; }, "primary_rig: names no rig of rigs ('hazcam')"},
  };
  for (const Bad& b : bad) {
    nlohmann::json edited = manifest;
    b.edit(edited);
    write(edited);
    const auto r = run("ingest '" + (dir / "t").string() + "'");
    EXPECT_EQ(r.exit_code, 1) << b.message;
    EXPECT_NE(r.err.find(manifest_path.string() + ": "), std::string::npos) << "names the manifest: " << r.err;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_EQ(rovernav::testing::StoreFingerprint(store), before) << b.message;
  }

  manifest["rigs"][1]["profile"] = "kitti";
  manifest["primary_rig"] = "navcam";
  write(manifest);
  ASSERT_EQ(run("ingest '" + (dir / "t").string() + "'").exit_code, 0);
  const auto info = run("info");
  EXPECT_NE(info.out.find("rig navcam: 4 frames, primary (stages default to it), sensor profile kitti"), std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("rig locam: 4 frames\n"), std::string::npos) << info.out;

  const nlohmann::json defaults = nlohmann::json::parse(RunCommand(kBinary + " vo --dump-config").out);
  const nlohmann::json kitti = nlohmann::json::parse(run("vo --traverse second --dump-config").out);
  const nlohmann::json locam = nlohmann::json::parse(run("vo --traverse second --rig locam --dump-config").out);
  EXPECT_EQ(locam, defaults) << "a rig without a profile has the built-in defaults";
  EXPECT_EQ(kitti["selection"]["max_corners"], 2000);
  EXPECT_EQ(kitti["max_depth_m"], 35);
  EXPECT_NE(defaults["selection"]["max_corners"], 2000);
  EXPECT_EQ(config::FirstDifference(kitti, defaults).empty(), false);
  // --config goes over the profile: its keys win, the profile's others stay.
  std::ofstream(dir / "depth.json") << R"({"max_depth_m": 20})";
  const nlohmann::json over = nlohmann::json::parse(
      run("vo --traverse second --config '" + (dir / "depth.json").string() + "' --dump-config").out);
  EXPECT_EQ(over["max_depth_m"], 20);
  EXPECT_EQ(over["selection"]["max_corners"], 2000);

  // No --rig: the primary rig, with its profile, and the stored run's configuration is the kitti one.
  const auto vo = run("vo --traverse second");
  ASSERT_EQ(vo.exit_code, 0) << vo.err;
  EXPECT_NE(vo.out.find("rig navcam: sensor profile 'kitti'"), std::string::npos) << vo.out;
  EXPECT_NE(vo.out.find("vo navcam: 4 frames processed"), std::string::npos) << vo.out;
  const auto stored = run("sql --csv \"SELECT json_extract(r.config_json, '$.selection.max_corners') AS corners FROM "
                          "stage_runs r JOIN camera_rigs c USING (rig_id) WHERE r.stage = 'vo' AND c.name = 'navcam'\"");
  EXPECT_EQ(stored.out, "corners\n2000\n") << stored.err;
  // The first traverse had no primary_rig key: its first rig.
  const auto first = run("vo --traverse first");
  EXPECT_NE(first.out.find("vo locam: 4 frames processed"), std::string::npos) << first.out;
  EXPECT_EQ(first.out.find("sensor profile"), std::string::npos) << first.out;
  fs::remove_all(dir);
}

}  // namespace config_cli
}  // namespace rovernav
