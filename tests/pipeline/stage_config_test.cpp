// The typed configuration of every stage (issue 26): each Options struct written as JSON, read
// back and equal, with every key changed; unknown keys and bad values refused naming the key;
// the KITTI settings as a configuration file; docs/config.md listing every key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "core/config_json.h"
#include "core/error.h"
#include "core/file_util.h"
#include "pipeline/stage_config.h"
#include "vo/kitti_check.h"
#include "pipeline/profiles.h"
#include "vo/options_json.h"

namespace rovernav::pipeline {
namespace {

// Gives every field another value inside its range, so that a round trip that dropped or
// mixed up a key would show.
class Perturber : public config::Visitor {
 public:
  void Number(const char*, double& value, const char*, config::Range range, const char*, bool) override {
    value = Another(value, range);
  }
  void Flag(const char*, bool& value, const char*) override { value = !value; }
  void Numbers(const char*, std::vector<double>& values, const char*, config::Range range, const char*, std::size_t,
               std::size_t size_exact) override {
    if (size_exact > 0 || values.empty()) {
      for (double& x : values) x = Another(x, range);
    } else {
      values.push_back(Another(values.back(), range));
    }
  }
  void Strings(const char*, std::vector<std::string>& values, const std::vector<std::string>& allowed, const char*,
               std::size_t) override {
    if (values.size() > 1) {
      values.pop_back();
    } else if (!allowed.empty()) {
      values = {allowed.back() == values.front() ? allowed.front() : allowed.back()};
    } else {
      values.push_back(values.front());
    }
  }

 protected:
  void Begin(const char*, const char*) override {}
  void End() override {}
  void IntegerImpl(const char*, long long& value, const char*, config::Range range, const char*) override {
    for (long long candidate : {value + 16, value + 1, value - 1}) {
      if (range.Contains(static_cast<double>(candidate))) {
        value = candidate;
        return;
      }
    }
  }
  void ChoiceImpl(const char*, int& index, const std::vector<std::string>& names, const char*) override {
    index = (index + 1) % static_cast<int>(names.size());
  }

 private:
  static double Another(double value, const config::Range& range) {
    if (std::isnan(value)) return range.Contains(0.5) ? 0.5 : range.min + 1;
    for (double candidate : {value * 2, value + 1, value - 1, (value + range.min) / 2, (value + range.max) / 2, value + 0.25})
      if (std::isfinite(candidate) && candidate != value && range.Contains(candidate)) return candidate;
    return value;
  }
};

// Leaves of a JSON object as dotted keys.
void Leaves(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
  for (const auto& item : j.items()) {
    if (item.value().is_object()) {
      Leaves(item.value(), prefix + item.key() + ".", out);
    } else {
      out.insert(prefix + item.key());
    }
  }
}

template <typename T>
void ExpectRoundTrip(const char* name) {
  SCOPED_TRACE(name);
  const T defaults{};
  const nlohmann::json dumped = config::ToJson(defaults);
  T read{};
  config::FromJson(nlohmann::json::parse(dumped.dump()), "dump.json", read);
  EXPECT_EQ(config::ToJson(read), dumped);

  T changed{};
  Perturber perturber;
  Visit(perturber, changed);
  const nlohmann::json changed_json = config::ToJson(changed);
  T read_changed{};
  config::FromJson(nlohmann::json::parse(changed_json.dump()), "changed.json", read_changed);
  EXPECT_EQ(config::ToJson(read_changed), changed_json) << "dump, read back, equal";
  // Every key took the changed value: no key is written but not read.
  std::set<std::string> keys;
  Leaves(dumped, "", keys);
  EXPECT_EQ(keys.size(), config::DescribeKeys(defaults).size());
  for (const std::string& key : keys) {
    const nlohmann::json::json_pointer pointer("/" + [&] {
      std::string p = key;
      std::replace(p.begin(), p.end(), '.', '/');
      return p;
    }());
    EXPECT_NE(changed_json.at(pointer), dumped.at(pointer)) << key << " was not changed, or not read back";
  }
}

TEST(StageConfigTest, EveryOptionsRoundTripsThroughJson) {
  ExpectRoundTrip<VoRunOptions>("vo");
  ExpectRoundTrip<MapRunOptions>("map");
  ExpectRoundTrip<HazardRunOptions>("hazard");
  ExpectRoundTrip<RoiConfig>("roi");
  ExpectRoundTrip<LocalizeRunOptions>("localize");
}

TEST(StageConfigTest, AReadConfigurationSetsTheStructs) {
  LocalizeRunOptions o;
  config::FromJson(nlohmann::json::parse(R"({"gate_m": 0.7, "min_landmark_size_m": 0.5, "vo_sigma_scale": [1, 1, 1, 2, 2, 2]})"),
                   "f.json", o);
  EXPECT_EQ(o.localize.gate_m, 0.7);
  EXPECT_EQ(o.min_landmark_size_m, 0.5);
  EXPECT_EQ(o.vo_sigma_scale[3], 2.0);
  EXPECT_EQ(o.localize.prior_sigma_m, localize::LocalizeOptions{}.prior_sigma_m) << "keys not given keep their defaults";

  RoiConfig roi;
  config::FromJson(nlohmann::json::parse(R"({"rover": {"whole_rocks": true, "icp_options": {"point_to_plane": false}},
      "orbital": {"min_rock_vote_share": 0.7, "sun_azimuth_deg": null, "train": {"weightings": ["majority", "distance"],
      "feature_sets": ["grey+gabor"]}}})"),
                   "roi.json", roi);
  EXPECT_TRUE(roi.rover.whole_rocks);
  EXPECT_FALSE(roi.rover.icp_options.point_to_plane);
  EXPECT_EQ(roi.orbital.min_rock_vote_share, 0.7);
  EXPECT_TRUE(std::isnan(roi.orbital.sun_azimuth_deg));
  EXPECT_EQ(roi.orbital.train.weightings, (std::vector<bool>{false, true}));
  EXPECT_EQ(roi.orbital.train.feature_sets, (std::vector<unsigned>{roi::kGrey | roi::kGabor}));

  HazardRunOptions hazard;
  config::FromJson(nlohmann::json::parse(R"({"detector": {"dense": {"enabled": false}}, "grid": {"min_obstacle_cells": 1}})"),
                   "h.json", hazard);
  EXPECT_FALSE(hazard.detector.dense.enabled);
  EXPECT_EQ(hazard.grid.min_obstacle_cells, 1);
}

TEST(StageConfigTest, UnknownKeysAndBadValuesAreRefusedNamingTheKey) {
  auto expect_error = [](const std::string& json, const std::string& message, auto options) {
    try {
      config::FromJson(nlohmann::json::parse(json), "cfg.json", options);
      ADD_FAILURE() << "no InputError for " << json;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), "cfg.json: " + message) << json;
    }
  };
  expect_error(R"({"motion": {"huber": 1}})", "motion.huber: unknown key", VoRunOptions{});
  expect_error(R"({"harris": {"k": 0.25}})", "harris.k: 0.25 is outside (0, 0.25)", VoRunOptions{});
  expect_error(R"({"odometry_prior": 1})", "odometry_prior: expected true or false, not 1", VoRunOptions{});
  expect_error(R"({"pyramid_level": 7})", "pyramid_level: 7 is outside [0, 6]", MapRunOptions{});
  expect_error(R"({"fill_min_directions": 9})", "fill_min_directions: 9 is outside [1, 8]", MapRunOptions{});
  expect_error(R"({"refine_window_px": 33})", "refine_window_px: 33 is outside [0, 31]", MapRunOptions{});
  expect_error(R"({"planes": "tilted"})", "planes: \"tilted\" is not one of ground, fronto", MapRunOptions{});
  expect_error(R"({"detector": {"corners": {"fast_threshold": 0}}})", "detector.corners.fast_threshold: 0 is outside [1, 255]", HazardRunOptions{});
  expect_error(R"({"grid": {"origin_xy_m": [0, 0]}})", "grid.origin_xy_m: unknown key", HazardRunOptions{});
  expect_error(R"({"orbital": {"detector": {"hessian_sigmas_px": []}}})",
               "orbital.detector.hessian_sigmas_px: expected at least 1 numbers", RoiConfig{});
  expect_error(R"({"orbital": {"train": {"weightings": ["vote"]}}})",
               "orbital.train.weightings: 'vote' is not one of majority, distance", RoiConfig{});
  expect_error(R"({"orbital": {"train": {"k_candidates": [1, 2.5]}}})", "orbital.train.k_candidates: expected whole numbers",
               RoiConfig{});
  expect_error(R"({"side": {}})", "side: unknown key", RoiConfig{});
  expect_error(R"({"vo_sigma_scale": [1, 1, 1, 1, 1, -1]})", "vo_sigma_scale: -1 is outside > 0", LocalizeRunOptions{});
  expect_error(R"({"prior_offset_deg": 200})", "prior_offset_deg: 200 is outside [-180, 180]", LocalizeRunOptions{});
  expect_error(R"({"gate_m": null})", "gate_m: expected a number, not null", LocalizeRunOptions{});
}

TEST(StageConfigTest, TheKittiProfileHoldsTheKittiOptions) {
  VoRunOptions o;
  StageRig rig{"kitti-06", "locam", "kitti", ShippedProfile("kitti", "test")};
  ApplyProfile(rig, "vo", o);
  EXPECT_EQ(config::ToJson(o.odometry), config::ToJson(vo::KittiOptions()));
  EXPECT_NE(config::ToJson(VoRunOptions{}.odometry), config::ToJson(vo::KittiOptions()));
  // The profile has no section for the other stages: they keep their defaults.
  MapRunOptions map;
  ApplyProfile(rig, "map", map);
  EXPECT_EQ(config::ToJson(map), config::ToJson(MapRunOptions{}));
}

TEST(StageConfigTest, EveryShippedProfileIsValidAndABadOneIsRefusedNamingTheKey) {
  ASSERT_FALSE(ShippedProfileNames().empty());
  for (const std::string& name : ShippedProfileNames()) EXPECT_NO_THROW(ShippedProfile(name, "test")) << name;
  const auto expect_error = [](const char* json, const std::string& message) {
    try {
      ValidateProfile(nlohmann::json::parse(json), "p.json");
      ADD_FAILURE() << json;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"stereo": {}})", "p.json: stereo: unknown section");
  expect_error(R"({"vo": {"max_depth_m": -1}})", "p.json: vo: max_depth_m: -1 is outside > 0");
  expect_error(R"({"roi": {"rover": {"no_key": 1}}})", "p.json: roi: rover.no_key: unknown key");
  expect_error(R"({"description": 3})", "p.json: description: expected a string");
  expect_error(R"([])", "p.json: a profile is a JSON object");
  try {
    ShippedProfile("no-such", "m.json: rigs[0].profile");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.json: rigs[0].profile: no sensor profile named 'no-such' (shipped: "),
              std::string::npos)
        << e.what();
  }
}

// docs/config.md holds each stage's table as MarkdownTable writes it; the tables are also written
// to the build tree (config_tables.md) for updating the page.
TEST(StageConfigTest, DocsListEveryKeyWithUnitDefaultAndRange) {
  const std::vector<std::pair<std::string, std::string>> tables = {
      {"vo", config::MarkdownTable(config::DescribeKeys(VoRunOptions{}))},
      {"map", config::MarkdownTable(config::DescribeKeys(MapRunOptions{}))},
      {"hazard", config::MarkdownTable(config::DescribeKeys(HazardRunOptions{}))},
      {"roi", config::MarkdownTable(config::DescribeKeys(RoiConfig{}))},
      {"localize", config::MarkdownTable(config::DescribeKeys(LocalizeRunOptions{}))}};
  std::string all;
  for (const auto& [stage, table] : tables) all += "### `rovernav " + stage + "`\n\n" + table + "\n";
  std::ofstream("config_tables.md") << all;
  const std::string docs = ReadFileText(std::string(ROVERNAV_SOURCE_DIR) + "/docs/config.md");
  for (const auto& [stage, table] : tables)
    EXPECT_NE(docs.find(table), std::string::npos)
        << "docs/config.md does not hold the " << stage << " table as the code describes it (see config_tables.md)";
}

}  // namespace
}  // namespace rovernav::pipeline
