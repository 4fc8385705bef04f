// rovernav map / eval map / replay --sol over a simulated tiny traverse.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/test_traverse.h"
#include "tiny_scene_fixture.h"
#include "core/error.h"
#include "pipeline/ingest.h"
#include "pipeline/evaluate.h"
#include "pipeline/map_stage.h"
#include "pipeline/replay_stage.h"
#include "pipeline/vo_stage.h"
#include "sim/sim_options.h"
#include "sim/simulator.h"
#include "store/map_table.h"
#include "store/query.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

class MapStageTest : public rovernav::testing::TinySceneTest {
 protected:
  void SetUp() override {
    TinySceneTest::SetUp();
    options_.rig = "navcam";  // the tiny scene's primary rig is locam
    options_.show_progress = false;
    options_.pose_source = PoseSource::kTruth;
  }
  MapRunOptions options_;
};

TEST_F(MapStageTest, StoresDepthPointsElevationAndCounters) {
  options_.frame_indices = {0, 2};
  const MapRunSummary summary = RunMapping(*store_, options_);
  EXPECT_EQ(summary.frames_processed, 2);
  EXPECT_GT(summary.mean_valid_fraction, 0.3);
  const auto frames = Frames("navcam");
  const auto map = store::FindMapFrame(*store_, frames[2].id);
  ASSERT_TRUE(map);
  EXPECT_EQ(map->depth_m.size(), static_cast<std::size_t>(map->camera.width * map->camera.height));
  EXPECT_EQ(map->points_site.size(), map->points_rover.size());
  EXPECT_EQ(map->pose_source, "truth");
  EXPECT_FALSE(store::FindMapFrame(*store_, frames[1].id));
  // Site points lie near the rover, within the mapped range.
  const Eigen::Vector3d rover = frames[2].T_site_body_truth->translation();
  for (std::size_t i = 0; i + 2 < map->points_site.size(); i += 300) {
    const Eigen::Vector3d p(map->points_site[i], map->points_site[i + 1], map->points_site[i + 2]);
    EXPECT_LT((p - rover).head<2>().norm(), 12.0);
  }
  const auto elevation = store::FindElevationMap(*store_, frames[2].id);
  ASSERT_TRUE(elevation);
  EXPECT_GT(elevation->filled_cells, 100);
  // Stored cut to the cells its points cover, on the lattice of the square around the rover: the
  // corner is a whole number of cells inside the square, each edge row and column holds points, and
  // the map is a fraction of the square (it kept all 267 x 267 cells, 1.1 MB, whatever it held).
  const double cell = options_.cell_size_m;
  const double cols_in = (elevation->min_x_m - (rover.x() - options_.max_range_m)) / cell;
  const double rows_in = ((rover.y() + options_.max_range_m) - elevation->max_y_m) / cell;
  EXPECT_NEAR(cols_in, std::round(cols_in), 1e-6);
  EXPECT_NEAR(rows_in, std::round(rows_in), 1e-6);
  EXPECT_GE(std::round(cols_in), 0);
  EXPECT_GE(std::round(rows_in), 0);
  const int side = static_cast<int>(std::ceil(2 * options_.max_range_m / cell - 1e-9));
  EXPECT_LE(elevation->cols + std::round(cols_in), side);
  EXPECT_LE(elevation->rows + std::round(rows_in), side);
  auto covered = [&](int r, int c) {
    return elevation->point_count[static_cast<std::size_t>(r) * elevation->cols + c] > 0;
  };
  bool top = false, bottom = false, left = false, right = false;
  for (int c = 0; c < elevation->cols; ++c) top |= covered(0, c), bottom |= covered(elevation->rows - 1, c);
  for (int r = 0; r < elevation->rows; ++r) left |= covered(r, 0), right |= covered(r, elevation->cols - 1);
  EXPECT_TRUE(top && bottom && left && right) << "a tight crop";
  EXPECT_LT(static_cast<double>(elevation->rows) * elevation->cols, 0.6 * side * side);
  const auto counters = store::GetWorkloadCounters(*store_, frames[2].id, "map");
  EXPECT_GT(counters.at("pixel_planes"), 0);
  // window_px 0: 17 px per 1024 px of width, at least 5 (the tiny scene's NavCam is 128 px wide).
  EXPECT_EQ(options_.window_px, 0);
  EXPECT_EQ(counters.at("window_px"), 5);
  // Every pixel is valid or rejected by exactly one reason (refinement and speckles are of "unique").
  EXPECT_EQ(counters.at("valid_pixels") + counters.at("invalid_texture") + counters.at("invalid_unique") +
                counters.at("invalid_unobserved") + counters.at("invalid_occluded"),
            counters.at("level_width") * counters.at("level_height"));
  EXPECT_LE(counters.at("invalid_refine") + counters.at("invalid_speckle"), counters.at("invalid_unique"));
  EXPECT_GT(counters.at("valid_pixels"), 0);
  // Hole filling fills some of the rejected pixels, after the counts; the planes followed the
  // terrain fitted in view (the simulator's ground around the rover).
  EXPECT_GT(counters.at("filled_pixels"), 0);
  EXPECT_LE(counters.at("filled_pixels"), counters.at("level_width") * counters.at("level_height") -
                                              counters.at("valid_pixels"));
  EXPECT_EQ(counters.at("ground_fitted"), 1);

  // Resumable: a second run adds nothing; --restart recomputes.
  EXPECT_EQ(RunMapping(*store_, options_).frames_already_done, 2);
  options_.restart = true;
  EXPECT_EQ(RunMapping(*store_, options_).frames_processed, 2);
}

TEST_F(MapStageTest, WithoutTheGroundFitThePlanesFollowTheAttitude) {
  options_.frame_indices = {0};
  options_.fit_ground = false;
  ASSERT_EQ(RunMapping(*store_, options_).frames_processed, 1);
  const auto frames = Frames("navcam");
  EXPECT_EQ(store::GetWorkloadCounters(*store_, frames[0].id, "map").at("ground_fitted"), 0);
}

TEST_F(MapStageTest, EvaluatesAgainstTheSimulatorDepth) {
  RunMapping(*store_, options_);
  rovernav::eval::MapEvalOptions eval;
  eval.rig = "navcam";
  eval.truth_dir = truth_dir().string();
  const rovernav::eval::MapEvaluation e = EvaluateMapping(*store_, eval);
  EXPECT_EQ(e.frames, 5);
  EXPECT_GT(e.completeness, 0.3);
  // The simulator writes the right view's depth: the pixels both cameras see are scored apart,
  // and a map misses fewer of them (what only the left camera sees cannot be matched).
  EXPECT_TRUE(std::isfinite(e.completeness_visible));
  EXPECT_GE(e.completeness_visible, e.completeness);
  EXPECT_LE(e.completeness_visible, 1.0);
  EXPECT_GT(e.points, 1000);
  EXPECT_LT(e.median_error_m, 0.05) << "tiny 128x128 NavCam frames: coarse but right";
  EXPECT_LE(e.median_error_m, e.mean_error_m * 1.5);
  EXPECT_GE(e.p90_error_m, e.median_error_m);
  EXPECT_LE(std::abs(e.mean_signed_error_m), e.mean_error_m + 1e-12);  // |mean(e)| <= mean(|e|)
  EXPECT_EQ(e.bins_m.size(), 8u);
  eval.truth_dir = (scene_dir() / "nowhere").string();
  EXPECT_THROW(EvaluateMapping(*store_, eval), InputError);
}

TEST_F(MapStageTest, RejectsBadFramesAndMissingPoses) {
  options_.frame_indices = {99};
  EXPECT_THROW(RunMapping(*store_, options_), InputError);
  options_.frame_indices = {};
  options_.pose_source = PoseSource::kVo;
  try {
    RunMapping(*store_, options_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run rovernav vo first"), std::string::npos) << e.what();
  }
}

SolReplayOptions Replay(int sol, const std::string& target) {
  SolReplayOptions options;
  options.sol = sol;
  options.target = target;
  return options;
}

TEST_F(MapStageTest, ReplaysASolFromStoredCounters) {
  EXPECT_THROW(ReplaySol(*store_, Replay(1, "v5qv")), InputError);  // nothing stored yet
  VoRunOptions vo;
  vo.show_progress = false;
  RunVisualOdometry(*store_, vo);
  options_.frame_indices = {0};
  RunMapping(*store_, options_);
  const SolReplay replay = ReplaySol(*store_, Replay(1, "v5qv"));
  EXPECT_EQ(replay.summary.steps, 6);  // 5 localization steps + 1 mapping step
  EXPECT_GT(replay.summary.max_step_s, 0.0);
  EXPECT_EQ(replay.summary.over_budget, 0) << "tiny frames are far inside the budgets";
  const auto rows = store::RunReadOnlyQuery(store_->db(), "SELECT count(*), sum(mode = 'mapping') FROM replay_steps");
  EXPECT_EQ(rows.rows[0][0].text, "6");
  EXPECT_EQ(rows.rows[0][1].text, "1");
  const SolReplay leon = ReplaySol(*store_, Replay(1, "leon3"));
  EXPECT_GT(leon.summary.max_step_s, 10 * replay.summary.max_step_s) << "the LEON3 alone is far slower";
}

}  // namespace
}  // namespace rovernav::pipeline
