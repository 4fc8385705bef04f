// Provenance of the stage runs (issue 26): each run that stores results records its resolved
// configuration, its SHA-256, the version and the commit; a resume under another configuration
// is refused naming the first differing key, with the store unchanged; --restart recomputes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "common/test_traverse.h"
#include "tiny_scene_fixture.h"
#include "core/config_json.h"
#include "core/error.h"
#include "core/version.h"
#include "pipeline/hazard_stage.h"
#include "pipeline/map_stage.h"
#include "pipeline/provenance.h"
#include "pipeline/stage_config.h"
#include "pipeline/vo_stage.h"
#include "store/stage_run_table.h"

namespace rovernav::pipeline {
namespace {

class ProvenanceTest : public rovernav::testing::TinySceneTest {
 protected:
  void SetUp() override {
    path_ = (rovernav::testing::MakeScratchDir(std::string("provenance-") +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name()) /
             "store.sqlite")
                .string();
    store_ = std::make_unique<store::Store>(path_);
    IngestOptions ingest;
    ingest.show_progress = false;
    IngestTraverse(*store_, scene_dir() / "traverse", ingest);
  }
  // Runs `run`, which must throw an InputError naming `key`, and checks the store is unchanged.
  template <typename Run>
  void ExpectRefused(Run run, const std::string& key) {
    const std::string before = rovernav::testing::StoreFingerprint(path_);
    try {
      run();
      ADD_FAILURE() << "no InputError for a resume under another configuration";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("first differing key: " + key + ","), std::string::npos) << what;
      EXPECT_NE(what.find("--restart"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    }
    EXPECT_EQ(rovernav::testing::StoreFingerprint(path_), before) << "the refusal writes nothing";
  }
  std::string path_;
};

TEST_F(ProvenanceTest, VoRecordsItsConfigurationAndRefusesAnotherOnResume) {
  VoRunOptions o;
  o.show_progress = false;
  RunVisualOdometry(*store_, o);
  auto runs = store::ListStageRuns(*store_);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].stage, "vo");
  EXPECT_EQ(nlohmann::json::parse(runs[0].config_json), config::ToJson(o));
  EXPECT_EQ(runs[0].config_sha256, ConfigSha256(config::ToJson(o)));
  EXPECT_EQ(runs[0].config_sha256.size(), 64u);
  EXPECT_EQ(runs[0].rovernav_version, kVersion);
  EXPECT_FALSE(runs[0].git_commit.empty());
  EXPECT_FALSE(runs[0].restart);

  // The same configuration again: nothing to do, nothing recorded.
  EXPECT_EQ(RunVisualOdometry(*store_, o).frames_processed, 0);
  EXPECT_EQ(store::ListStageRuns(*store_).size(), 1u);

  VoRunOptions other = o;
  other.odometry.harris.threshold = 50;
  ExpectRefused([&] { RunVisualOdometry(*store_, other); }, "harris.threshold");
  other.restart = true;
  EXPECT_GT(RunVisualOdometry(*store_, other).frames_processed, 0);
  runs = store::ListStageRuns(*store_);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_TRUE(runs[1].restart);
  EXPECT_NE(runs[1].config_sha256, runs[0].config_sha256);
  // rovernav info lists both runs with their hashes.
  const std::string info = FormatStageRuns(*store_);
  EXPECT_NE(info.find("vo run " + std::to_string(runs[0].run_id) + ": traverse"), std::string::npos) << info;
  EXPECT_NE(info.find("config " + runs[0].config_sha256.substr(0, 12)), std::string::npos) << info;
  EXPECT_NE(info.find("config " + runs[1].config_sha256.substr(0, 12) + " (restart)"), std::string::npos) << info;
}

TEST_F(ProvenanceTest, MapAndHazardRefuseAResumeUnderAnotherConfiguration) {
  MapRunOptions map;
  map.show_progress = false;
  map.pose_source = PoseSource::kTruth;
  map.frame_indices = {0};
  map.num_planes = 32;
  RunMapping(*store_, map);
  MapRunOptions map_other = map;
  map_other.frame_indices = {1};  // a new frame, but the rig's results would mix two configurations
  map_other.num_planes = 48;
  ExpectRefused([&] { RunMapping(*store_, map_other); }, "num_planes");
  map_other.num_planes = 32;
  EXPECT_EQ(RunMapping(*store_, map_other).frames_processed, 1) << "the same configuration resumes";

  HazardRunOptions hazard;
  hazard.show_progress = false;
  hazard.pose_source = PoseSource::kTruth;
  hazard.frame_indices = {0};
  RunHazardDetection(*store_, hazard);
  HazardRunOptions hazard_other = hazard;
  hazard_other.frame_indices = {0, 1};
  hazard_other.grid.height_threshold_m = 0.2;
  ExpectRefused([&] { RunHazardDetection(*store_, hazard_other); }, "grid.height_threshold_m");
  hazard_other.restart = true;
  EXPECT_EQ(RunHazardDetection(*store_, hazard_other).frames_processed, 2);

  std::vector<std::string> stages;
  for (const auto& run : store::ListStageRuns(*store_)) stages.push_back(run.stage);
  EXPECT_EQ(stages, (std::vector<std::string>{"map", "map", "hazard", "hazard"}));
}

}  // namespace
}  // namespace rovernav::pipeline
