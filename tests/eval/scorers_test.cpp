// The scorers of src/eval on hand-made data: VO and localization errors, the depth-map errors, and
// the check that a truth folder belongs to the traverse scored.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/test_traverse.h"
#include "core/error.h"
#include "eval/localize_eval.h"
#include "eval/map_eval.h"
#include "eval/sim_truth.h"
#include "eval/truth_depth.h"
#include "eval/vo_eval.h"

namespace rovernav::eval {
namespace {

namespace fs = std::filesystem;

Rigid3d At(double x, double y) { return MakeRigid(Eigen::Vector3d(x, y, 0), Eigen::Quaterniond::Identity()); }

TEST(ScoreVisualOdometry, ErrorsAgainstTheTruthAndTheWheelPrior) {
  // 10 m straight along x; VO drifts 0.1 m in y per frame, the wheels 0.3 m in x at the end.
  std::vector<Rigid3d> truth, vo, wheel;
  for (int i = 0; i <= 10; ++i) {
    truth.push_back(At(i, 0));
    vo.push_back(At(i, 0.1 * i));
    wheel.push_back(At(i + (i == 10 ? 0.3 : 0.0), 0));
  }
  const VoEvaluation e = ScoreVisualOdometry(truth, vo, wheel);
  EXPECT_EQ(e.frames, 11);
  EXPECT_DOUBLE_EQ(e.distance_m, 10.0);
  EXPECT_NEAR(e.final_error_m, 1.0, 1e-12);
  EXPECT_NEAR(e.final_error_pct, 10.0, 1e-10);
  EXPECT_NEAR(e.max_error_m, 1.0, 1e-12);
  EXPECT_NEAR(e.wheel_final_error_m, 0.3, 1e-12);
  ASSERT_EQ(e.segments.size(), 3u);  // 10, 20, 50 % of a traverse under 100 m
  EXPECT_NEAR(e.segments[0].length_m, 1.0, 1e-12);
  EXPECT_NEAR(e.segments[0].error_pct, 10.0, 1e-9);  // 0.1 m across per 1 m
  EXPECT_EQ(ScoreVisualOdometry(truth, vo, {}).wheel_final_error_m, -1) << "no prior";
}

TEST(ScoreLocalization, VoAnchoredOnTheTrueStartAndLocalizedErrors) {
  LocalizationRunTruth run;
  run.run_id = 7;
  run.decision = "localized";
  for (int i = 0; i < 4; ++i) {
    run.T_site_body_truth.push_back(At(10 + i, 5));
    run.T_site_body_vo.push_back(At(i, 0.2 * i));  // VO's own origin; drifts 0.2 m per keyframe
  }
  run.localized.push_back({1, Eigen::Vector3d(11, 5.3, 0), Eigen::Matrix3d::Identity()});
  run.localized.push_back({3, Eigen::Vector3d(13, 4.9, 0), Eigen::Matrix3d::Identity()});
  LocalizationTracks tracks;
  const LocalizeEvaluation e = ScoreLocalization(run, "test", &tracks);
  EXPECT_EQ(e.keyframes, 4);
  EXPECT_NEAR(e.vo_only_final_error_m, 0.6, 1e-12);
  EXPECT_NEAR(e.vo_only_rms_error_m, std::sqrt((0.04 + 0.16 + 0.36) / 4), 1e-12);
  EXPECT_NEAR(e.final_error_m, 0.1, 1e-12);
  EXPECT_NEAR(e.max_error_m, 0.3, 1e-12);
  EXPECT_NEAR(e.rms_error_m, std::sqrt((0.09 + 0.01) / 2), 1e-12);
  ASSERT_EQ(tracks.vo.size(), 4u);
  EXPECT_NEAR((tracks.vo[0] - Eigen::Vector3d(10, 5, 0)).norm(), 0, 1e-12);

  run.localized.clear();
  EXPECT_THROW(ScoreLocalization(run, "test", nullptr), InputError) << "localized without poses";
  run.decision = "not_localized";
  EXPECT_TRUE(std::isnan(ScoreLocalization(run, "test", nullptr).rms_error_m));
  run.T_site_body_truth.resize(1);
  run.T_site_body_vo.resize(1);
  EXPECT_THROW(ScoreLocalization(run, "test", nullptr), InputError) << "one keyframe";
}

TEST(MapScorer, ErrorsAlongTheRayAndCompleteness) {
  PinholeIntrinsics camera;
  camera.width = 4;
  camera.height = 2;
  camera.fx = camera.fy = 100;
  camera.cx = 1.5;
  camera.cy = 0.5;
  cv::Mat truth(2, 4, CV_32F, cv::Scalar(2.0f));
  truth.at<float>(0, 3) = 9.0f;  // beyond max range: not counted
  std::vector<float> depth(8, 2.01f);
  depth[1] = NAN;  // a truth pixel in range without depth
  MapScorer scorer(4.0);
  scorer.AddFrame(camera, depth, truth);
  const MapEvaluation e = scorer.Result();
  EXPECT_EQ(e.frames, 1);
  EXPECT_EQ(e.points, 6);
  EXPECT_NEAR(e.completeness, 6.0 / 7.0, 1e-12);
  EXPECT_NEAR(e.median_error_m, 0.01, 1e-4);  // off-axis pixels are a little longer along their ray
  EXPECT_GT(e.mean_signed_error_m, 0) << "too far";
  EXPECT_EQ(e.pct_over_2cm, 0);
  ASSERT_EQ(e.bins_m.size(), 8u);
  EXPECT_TRUE(std::isnan(e.bins_m[0]));
  EXPECT_NEAR(e.bins_m[4], e.mean_error_m, 1e-9);  // every point at 2 m (the mean sums floats)
}

TEST(MapScorer, CompletenessVisibleCountsOnlyPixelsBothCamerasSee) {
  PinholeIntrinsics camera;
  camera.width = 4;
  camera.height = 1;
  camera.fx = camera.fy = 100;
  camera.cx = 1.5;
  camera.cy = 0;
  const cv::Mat truth(1, 4, CV_32F, cv::Scalar(2.0f));
  std::vector<float> depth = {2.0f, NAN, 2.0f, NAN};
  cv::Mat visible(1, 4, CV_8U, cv::Scalar(1));
  visible.at<std::uint8_t>(0, 3) = 0;  // a hole only the left camera sees is not held against the map
  MapScorer scorer(4.0);
  scorer.AddFrame(camera, depth, truth, visible);
  MapEvaluation e = scorer.Result();
  EXPECT_NEAR(e.completeness, 0.5, 1e-12);
  EXPECT_NEAR(e.completeness_visible, 2.0 / 3.0, 1e-12);
  scorer.AddFrame(camera, depth, truth);  // a frame without the right view's truth
  e = scorer.Result();
  EXPECT_TRUE(std::isnan(e.completeness_visible));
  EXPECT_NEAR(e.completeness, 0.5, 1e-12);
}

// A rectified-like rig looking at a wall 2 m away, with a nearer box in front of the right camera
// only: left pixels whose point the box hides from the right camera, or that project outside it,
// are not visible.
TEST(VisibleInBothViews, ProjectsIntoTheRightCameraAndTestsItsDepth) {
  StereoRig rig;
  rig.name = "test";
  rig.left.width = rig.right.width = 40;
  rig.left.height = rig.right.height = 10;
  rig.left.fx = rig.left.fy = rig.right.fx = rig.right.fy = 50;
  rig.left.cx = rig.right.cx = 19.5;
  rig.left.cy = rig.right.cy = 4.5;
  rig.T_right_left.translation() = Eigen::Vector3d(-0.4, 0, 0);  // right camera 0.4 m to the right
  const cv::Mat left(10, 40, CV_32F, cv::Scalar(2.0f));
  cv::Mat right(10, 40, CV_32F, cv::Scalar(2.0f));
  right(cv::Rect(20, 0, 5, 10)).setTo(1.0f);  // something nearer in front of the right camera
  const cv::Mat visible = VisibleInBothViews(rig, left, right);
  // Disparity 50 * 0.4 / 2 = 10 px: left u lands on right u - 10.
  EXPECT_EQ(visible.at<std::uint8_t>(5, 5), 0) << "outside the right image";
  EXPECT_EQ(visible.at<std::uint8_t>(5, 15), 1);
  EXPECT_EQ(visible.at<std::uint8_t>(5, 32), 0) << "hidden by the nearer surface at right u 22";
  EXPECT_EQ(visible.at<std::uint8_t>(5, 39), 1);
  cv::Mat sky = left.clone();
  sky.at<float>(5, 15) = 0;  // no terrain
  EXPECT_EQ(VisibleInBothViews(rig, sky, right).at<std::uint8_t>(5, 15), 0);
  EXPECT_THROW(VisibleInBothViews(rig, left, right(cv::Rect(0, 0, 30, 10))), InputError);
}

// truth.json's depth_right: absent for older scenes (an empty map), a bad file names itself.
TEST(TruthDepthMaps, RightViewDepthIsOptionalAndCheckedWhenGiven) {
  const fs::path dir = rovernav::testing::MakeScratchDir("eval-truth-right");
  fs::create_directories(dir / "depth" / "navcam");
  nlohmann::json truth;
  truth["frames"] = nlohmann::json::array(
      {{{"rig", "navcam"}, {"timestamp_s", 1.0}, {"depth_left", "depth/navcam/000000.tif"}},
       {{"rig", "navcam"},
        {"timestamp_s", 2.0},
        {"depth_left", "depth/navcam/000001.tif"},
        {"depth_right", "depth/navcam/000001_R.tif"}}});
  std::ofstream(dir / "truth.json") << truth.dump();
  std::ofstream(dir / "depth" / "navcam" / "000001_R.tif") << "not a tiff";
  const TruthDepthMaps maps(dir, "navcam");
  EXPECT_TRUE(maps.LoadRightAt(1.0).empty());
  try {
    maps.LoadRightAt(2.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000001_R.tif"), std::string::npos) << e.what();
  }
}

TEST(CheckTruthOfTraverse, RefusesAnotherScenesTruth) {
  const fs::path dir = rovernav::testing::MakeScratchDir("eval-truth-check");
  EXPECT_THROW(CheckTruthOfTraverse(dir, "t", {}), InputError) << "no truth.json";
  nlohmann::json truth;
  truth["frames"] = nlohmann::json::array(
      {{{"rig", "locam"}, {"timestamp_s", 1.0}, {"truth_pose", {{"position", {1.0, 2.0, 0.0}}}}}});
  std::ofstream(dir / "truth.json") << truth.dump();
  EXPECT_NO_THROW(CheckTruthOfTraverse(dir, "t", {{"locam", 1.0, Eigen::Vector3d(1, 2, 0)}}));
  EXPECT_THROW(CheckTruthOfTraverse(dir, "t", {{"locam", 2.0, Eigen::Vector3d(1, 2, 0)}}), InputError)
      << "no frame at that time";
  EXPECT_THROW(CheckTruthOfTraverse(dir, "t", {{"locam", 1.0, Eigen::Vector3d(1, 2.01, 0)}}), InputError)
      << "1 cm off";
  std::ofstream(dir / "truth.json") << "{";
  EXPECT_THROW(CheckTruthOfTraverse(dir, "t", {}), InputError) << "not JSON";
}

}  // namespace
}  // namespace rovernav::eval
