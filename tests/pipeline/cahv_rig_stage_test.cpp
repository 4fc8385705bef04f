// The stages on a CAHV-family rig (issue 27 item 2): the tiny scene's LocCam and NavCam re-imaged
// through CAHVOR eyes with strong barrel distortion (common/cahvor_traverse.h). Each stage runs on
// the rectified pair and must give what it gives on the pinhole original, within the loss of one
// resampling; the truth is scored on the rectified grid (eval::RectifiedTruthDepth).
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "common/cahvor_traverse.h"
#include "common/test_traverse.h"
#include "core/error.h"
#include "pipeline/evaluate.h"
#include "pipeline/hazard_stage.h"
#include "pipeline/ingest.h"
#include "pipeline/map_stage.h"
#include "pipeline/vo_stage.h"
#include "sim/sim_options.h"
#include "sim/simulator.h"
#include "store/map_table.h"
#include "store/query.h"
#include "store/vo_table.h"
#include "tiny_scene_fixture.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

// r1 = -0.1 moves the LocCam's corners (field angle ~40 degrees) ~7 % toward the centre.
const Eigen::Vector3d kBarrel(0, -0.1, 0);

class CahvRigStageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("cahv-rig-stage"));
    scene_ = new fs::path(rovernav::testing::TinyScene(*dir_));
    for (const char* rig : {"locam", "navcam"}) {
      rovernav::testing::WriteCahvorScene(*scene_, *dir_ / rig, rig, kBarrel);
    }
    rovernav::testing::WriteCahvorScene(*scene_, *dir_ / "locam-r0", "locam", Eigen::Vector3d::Zero());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
  }
  // A fresh in-memory store holding the traverse of `scene` (the original or a CAHVOR copy).
  static std::unique_ptr<store::Store> StoreOf(const fs::path& scene) {
    auto store = std::make_unique<store::Store>(":memory:");
    IngestOptions ingest;
    ingest.show_progress = false;
    IngestTraverse(*store, scene / "traverse", ingest);
    return store;
  }
  static fs::path CahvorScene(const std::string& rig) { return *dir_ / rig; }
  static inline fs::path* dir_ = nullptr;
  static inline fs::path* scene_ = nullptr;
};

TEST_F(CahvRigStageTest, IngestKeepsTheModelsAndFrameCamerasShowsThem) {
  auto store = StoreOf(CahvorScene("locam"));
  const auto traverse = store->ResolveTraverse("");
  const store::RigRecord rig = store->PrimaryRig(traverse);
  ASSERT_TRUE(rig.rig.left_model && rig.rig.right_model);
  EXPECT_EQ(rig.rig.left_model->type, CahvModelType::kCahvor);
  EXPECT_EQ(rig.rig.left_model->R, kBarrel);
  // The pinhole columns hold the rectified pair: the left model's size, rows aligned.
  EXPECT_EQ(rig.rig.left.width, 160);
  EXPECT_NEAR(rig.rig.BaselineM(), 0.12, 1e-9);
  const store::QueryResult cameras =
      store::RunReadOnlyQuery(store->db(), "SELECT DISTINCT eye, model_type, json_extract(model_json, '$.R[1]') "
                                      "FROM frame_cameras ORDER BY eye");
  ASSERT_EQ(cameras.rows.size(), 2u);
  EXPECT_EQ(cameras.rows[0][0].text, "left");
  EXPECT_EQ(cameras.rows[0][1].text, "CAHVOR");
  EXPECT_EQ(std::stod(cameras.rows[0][2].text), -0.1);
  // `rovernav sql` runs views with an untrusted schema: a pinhole rig's rows read there as well.
  auto pinhole = StoreOf(*scene_);
  const store::QueryResult intrinsics = store::RunReadOnlyQuery(
      pinhole->db(), "SELECT DISTINCT instrument, model_type, json_extract(model_json, '$.fx') FROM frame_cameras "
                     "WHERE eye = 'left' ORDER BY instrument");
  ASSERT_EQ(intrinsics.rows.size(), 2u);
  EXPECT_EQ(intrinsics.rows[0][0].text, "locam");
  EXPECT_EQ(intrinsics.rows[0][1].text, "pinhole");
  EXPECT_NEAR(std::stod(intrinsics.rows[0][2].text), pinhole->PrimaryRig(pinhole->ResolveTraverse("")).rig.left.fx, 1e-6);  // printed to 10 digits
}

TEST_F(CahvRigStageTest, VoOnTheRectifiedPairTracksAsOnThePinholeRig) {
  VoRunOptions options;
  options.show_progress = false;
  auto pinhole = StoreOf(*scene_);
  RunVisualOdometry(*pinhole, options);
  const eval::VoEvaluation reference = EvaluateVisualOdometry(*pinhole, {});
  auto cahvor = StoreOf(CahvorScene("locam"));
  const VoRunSummary summary = RunVisualOdometry(*cahvor, options);
  EXPECT_EQ(summary.frames_lost, 0);
  const eval::VoEvaluation e = EvaluateVisualOdometry(*cahvor, {});
  EXPECT_EQ(e.frames, reference.frames);
  std::printf("vo final error: pinhole %.4f m, CAHVOR %.4f m over %.2f m\n", reference.final_error_m, e.final_error_m,
              e.distance_m);
  // One resampling blurs the 160 x 120 images a little: 0.02 to 0.07 m over 2 m for r1 of -0.1
  // to -0.03, against 0.025 m on the originals; the VO suite's own bound is 10 %.
  EXPECT_LT(e.final_error_m, 0.05 * e.distance_m);
}

// With R = 0 the CAHVOR images are the pinhole images pixel for pixel, so any difference in the
// trajectory is the rig's geometry (rectified intrinsics, baseline, T_body_left) being wrong.
TEST_F(CahvRigStageTest, UndistortedCahvorRigGivesThePinholeRigsTrajectory) {
  VoRunOptions options;
  options.show_progress = false;
  auto pinhole = StoreOf(*scene_);
  RunVisualOdometry(*pinhole, options);
  auto cahvor = StoreOf(*dir_ / "locam-r0");
  RunVisualOdometry(*cahvor, options);
  auto frames_of = [](store::Store& store) {
    const store::TraverseRecord traverse = store.ResolveTraverse("");
    return store.ListFrames(traverse.id, store.PrimaryRig(traverse).id);
  };
  const auto pinhole_frames = frames_of(*pinhole), cahvor_frames = frames_of(*cahvor);
  ASSERT_EQ(pinhole_frames.size(), cahvor_frames.size());
  ASSERT_GE(pinhole_frames.size(), 3u);
  for (std::size_t i = 0; i < pinhole_frames.size(); ++i) {
    const Rigid3d a = store::FindVoFrame(*pinhole, pinhole_frames[i].id)->T_site_body;
    const Rigid3d b = store::FindVoFrame(*cahvor, cahvor_frames[i].id)->T_site_body;
    EXPECT_LT((a.translation() - b.translation()).norm(), 1e-6) << "frame " << i;
  }
}

TEST_F(CahvRigStageTest, MapOnTheRectifiedPairScoresAsOnThePinholeRig) {
  MapRunOptions options;
  options.show_progress = false;
  options.pose_source = PoseSource::kTruth;
  eval::MapEvalOptions eval;
  auto pinhole = StoreOf(*scene_);
  options.rig = eval.rig = "navcam";
  eval.truth_dir = (*scene_ / "truth").string();
  RunMapping(*pinhole, options);
  const eval::MapEvaluation reference = EvaluateMapping(*pinhole, eval);
  auto cahvor = StoreOf(CahvorScene("navcam"));
  options.rig = eval.rig = "";
  eval.truth_dir = (CahvorScene("navcam") / "truth").string();
  RunMapping(*cahvor, options);
  const eval::MapEvaluation e = EvaluateMapping(*cahvor, eval);
  std::printf("map: pinhole mean %.4f m completeness %.3f; CAHVOR mean %.4f m completeness %.3f\n",
              reference.mean_error_m, reference.completeness, e.mean_error_m, e.completeness);
  EXPECT_EQ(e.frames, reference.frames);
  EXPECT_LT(e.mean_error_m, 1.5 * reference.mean_error_m + 0.005);
  EXPECT_GT(e.completeness, 0.7 * reference.completeness);
}

TEST_F(CahvRigStageTest, HazardOnTheRectifiedPairFindsThePinholeRigsObstacles) {
  HazardRunOptions options;
  options.show_progress = false;
  options.pose_source = PoseSource::kTruth;
  auto pinhole = StoreOf(*scene_);
  const HazardRunSummary reference = RunHazardDetection(*pinhole, options);
  auto cahvor = StoreOf(CahvorScene("locam"));
  const HazardRunSummary summary = RunHazardDetection(*cahvor, options);
  std::printf("hazard: pinhole %d candidates, %d obstacle cells; CAHVOR %d candidates, %d obstacle cells\n",
              reference.candidates, reference.obstacle_cells, summary.candidates, summary.obstacle_cells);
  EXPECT_EQ(summary.frames_processed, reference.frames_processed);
  // The candidates are the rocks in view; the obstacle cells they confirm over five frames vary
  // with the resampling (61 on the originals, 73 and 8 for r1 of -0.03 and -0.1), so only their
  // presence is held here, and the f1_5 of a whole traverse is the measure (docs/accuracy.md).
  ASSERT_GT(reference.candidates, 0);
  EXPECT_GT(summary.candidates, reference.candidates * 3 / 4);
  EXPECT_LT(summary.candidates, reference.candidates * 5 / 4);
  EXPECT_GT(summary.obstacle_cells, 0);
  // The truth depth is of the original pixels: the diagnostic refuses a rectified rig.
  options.truth_depth_dir = (CahvorScene("locam") / "truth").string();
  options.restart = true;
  EXPECT_THROW(RunHazardDetection(*cahvor, options), InputError);
}

// The simulator's front Hazcam (a CAHVORE fisheye, sim/cahv_eye.h) end to end: ingest derives the
// rectified pair, vo runs on it with the rig's `hazcam` profile, and tracks against the truth.
TEST(HazcamTraverse, VoTracksASimulatedCahvoreFisheye) {
  const fs::path dir = rovernav::testing::MakeScratchDir("hazcam-vo");
  sim::SimOptions o = sim::Preset("tiny");
  o.seed = 5;
  o.locam.enabled = false;
  o.navcam.enabled = false;
  o.hazcam.enabled = true;
  o.hazcam.width = o.hazcam.height = 256;  // half the preset's 512: tiny's 128 leaves too few corners
  o.orbital.enabled = false;
  o.write_depth = false;
  o.path.length_m = 3;
  sim::Simulate(o, dir / "scene", 2, false);
  store::Store store(":memory:");
  IngestOptions ingest;
  ingest.show_progress = false;
  IngestTraverse(store, dir / "scene" / "traverse", ingest);
  const store::RigRecord rig = store.PrimaryRig(store.ResolveTraverse(""));
  ASSERT_TRUE(rig.rig.left_model);
  EXPECT_EQ(rig.rig.left_model->type, CahvModelType::kCahvore);
  EXPECT_EQ(rig.profile, "hazcam");
  VoRunOptions options;
  options.show_progress = false;
  const VoRunSummary summary = RunVisualOdometry(store, options);
  EXPECT_EQ(summary.frames_lost, 0);
  const eval::VoEvaluation e = EvaluateVisualOdometry(store, {});
  std::printf("hazcam vo: %.4f m over %.2f m (wheel odometry %.4f m), %d frames\n", e.final_error_m, e.distance_m,
              e.wheel_final_error_m, e.frames);
  EXPECT_GT(e.distance_m, 2.5);
  EXPECT_LT(e.final_error_m, 0.03 * e.distance_m);
  EXPECT_LT(e.final_error_m, e.wheel_final_error_m);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rovernav::pipeline
