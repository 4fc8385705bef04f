// rovernav vo over a simulated tiny traverse: rows and workload counters stored, resume after
// the last stored frame, --restart, and the evaluation against the simulator's truth.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/test_traverse.h"
#include "tiny_scene_fixture.h"
#include "core/error.h"
#include "pipeline/ingest.h"
#include "pipeline/kitti_import.h"
#include "pipeline/evaluate.h"
#include "pipeline/vo_stage.h"
#include "sim/sim_options.h"
#include "sim/simulator.h"
#include "store/query.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

class VoStageTest : public rovernav::testing::TinySceneTest {
 protected:
  void SetUp() override {
    TinySceneTest::SetUp();
    options_.show_progress = false;
  }
  VoRunOptions options_;
};

TEST_F(VoStageTest, StoresPosesDescriptorsAndWorkloadCounters) {
  const VoRunSummary summary = RunVisualOdometry(*store_, options_);
  const auto frames = Frames("locam");
  ASSERT_GE(frames.size(), 3u);
  EXPECT_EQ(summary.frames_processed, static_cast<int>(frames.size()));
  for (const store::FrameInfo& frame : frames) {
    const auto vo = store::FindVoFrame(*store_, frame.id);
    ASSERT_TRUE(vo);
    EXPECT_EQ(vo->descriptors_left.size() / 128, vo->keypoints_left.size() / 3);
    EXPECT_GT(vo->keypoints_left.size(), 30u);
    EXPECT_TRUE(vo->covariance_site_body.allFinite());
    const auto counters = store::GetWorkloadCounters(*store_, frame.id, "vo");
    EXPECT_EQ(counters.at("image_width"), 160);
    EXPECT_GT(counters.at("pixels_convolved"), 0);
    EXPECT_GE(counters.at("corners_detected"), counters.at("corners_selected"));
  }
  // The first frame sits at the traverse's initial pose; uncertainty grows along the way.
  const auto first = store::FindVoFrame(*store_, frames.front().id);
  EXPECT_LT((first->T_site_body.translation() - frames.front().T_site_body_prior->translation()).norm(), 1e-9);
  const auto last = store::FindVoFrame(*store_, frames.back().id);
  EXPECT_GT(last->covariance_site_body.trace(), first->covariance_site_body.trace());
  EXPECT_TRUE(last->motion_valid);

  const rovernav::eval::VoEvaluation e = EvaluateVisualOdometry(*store_, {});
  EXPECT_EQ(e.frames, static_cast<int>(frames.size()));
  EXPECT_GT(e.distance_m, 1.0);
  EXPECT_LT(e.final_error_m, 0.1 * e.distance_m) << "VO should track a clean simulated traverse";
  EXPECT_EQ(e.segments.size(), 3u);
}

TEST_F(VoStageTest, ResumesAfterTheLastStoredFrameAndRestartRecomputes) {
  RunVisualOdometry(*store_, options_);
  const auto frames = Frames("locam");
  const Rigid3d full_last = store::FindVoFrame(*store_, frames.back().id)->T_site_body;
  // Lose the last two frames' rows, as a killed run would, then resume.
  {
    store::Transaction transaction(store_->db());
    store::DeleteVoFrames(*store_, {frames[frames.size() - 2].id, frames.back().id});
    transaction.Commit();
  }
  const VoRunSummary resumed = RunVisualOdometry(*store_, options_);
  EXPECT_EQ(resumed.frames_processed, 2);
  EXPECT_EQ(resumed.frames_already_done, static_cast<int>(frames.size()) - 2);
  // Every frame has its row again, and the resumed tracker, re-primed from the stored keyframe,
  // ends where the uninterrupted run ended.
  for (const store::FrameInfo& frame : frames) EXPECT_TRUE(store::FindVoFrame(*store_, frame.id));
  const Rigid3d resumed_last = store::FindVoFrame(*store_, frames.back().id)->T_site_body;
  EXPECT_LT((resumed_last.translation() - full_last.translation()).norm(), 1e-6);

  const VoRunSummary nothing = RunVisualOdometry(*store_, options_);
  EXPECT_EQ(nothing.frames_processed, 0);
  options_.restart = true;
  const VoRunSummary again = RunVisualOdometry(*store_, options_);
  EXPECT_EQ(again.frames_processed, static_cast<int>(frames.size()));
  const Rigid3d restarted_last = store::FindVoFrame(*store_, frames.back().id)->T_site_body;
  EXPECT_LT((restarted_last.translation() - full_last.translation()).norm(), 1e-9) << "seeded: same result";
}

TEST_F(VoStageTest, ErrorsNameWhatIsMissing) {
  options_.rig = "hazcam";
  try {
    RunVisualOdometry(*store_, options_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no rig named 'hazcam'"), std::string::npos) << e.what();
  }
  try {
    EvaluateVisualOdometry(*store_, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run rovernav vo first"), std::string::npos) << e.what();
  }
}

TEST(KittiImport, ImportsTheSharedSequenceAsAnEarthTraverse) {
  const fs::path sequence = fs::path(ROVERNAV_SHARED_DATA) / "kitti-odometry-06";
  if (!fs::exists(sequence)) GTEST_SKIP() << "../shared/data/kitti-odometry-06 is absent on this machine";
  store::Store store(":memory:");
  IngestOptions ingest;
  ingest.show_progress = false;
  const IngestSummary summary = IngestManifest(store, KittiManifest(sequence, 5), ingest);
  EXPECT_EQ(summary.frames_added, 5);
  const auto site = store.ListSites().front();
  EXPECT_EQ(site.body, "Earth");
  EXPECT_NEAR(site.inv_f, 298.257223563, 1e-9);
  const auto frames = store.ListFrames(summary.traverse_id);
  ASSERT_TRUE(frames[4].T_site_body_truth);
  // KITTI's camera z (forward) is the body's x: the car drives along +x of the site frame.
  EXPECT_GT(frames[4].T_site_body_truth->translation().x(), 1.0);
  EXPECT_LT(std::abs(frames[4].T_site_body_truth->translation().z()), 0.3);
  const auto rig = store.GetRig(frames[0].rig_id);
  EXPECT_NEAR(rig.rig.BaselineM(), 0.537, 0.001);
}

TEST(KittiImport, MissingCalibrationIsAnInputError) {
  const fs::path dir = rovernav::testing::MakeScratchDir("kitti-bad");
  fs::create_directories(dir / "image_l");
  fs::create_directories(dir / "image_r");
  EXPECT_THROW(KittiManifest(dir), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rovernav::pipeline
