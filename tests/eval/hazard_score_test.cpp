// eval hazard's two scoring rules on a hand-made obstacle map: 001 section 3.1's object-wise
// f1_5 with its don't-care band, and the strict rule it replaced as the headline (f1_5_strict).
#include <gtest/gtest.h>

#include <cmath>

#include "common/synthetic_stereo.h"
#include "core/error.h"
#include "eval/hazard_eval.h"

namespace rovernav::eval {
namespace {

class HazardScoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grid_options_.origin_xy_m = Eigen::Vector2d(-20, -20);
    grid_options_.width_cells = grid_options_.height_cells = 400;
    grid_ = std::make_unique<hazard::OccupancyGrid>(grid_options_);
    run_.rig = testing::MastRig();
    run_.T_site_body = {Rigid3d::Identity()};
    run_.frames.resize(1);
    run_.grid = grid_options_;
    run_.depth_source = "stereo";
    run_.final_grid = grid_.get();
    const std::vector<Eigen::Vector2d> fov = hazard::OccupancyGrid::FieldOfView(Rigid3d::Identity(), run_.rig, 10);
    apex_ = fov[0];
    forward_ = (0.5 * (fov[1] + fov[2]) - fov[0]).normalized();
    left_ = Eigen::Vector2d(-forward_.y(), forward_.x());
  }

  // A point range_m ahead of the camera and lateral_m to its left.
  Eigen::Vector2d Ahead(double range_m, double lateral_m = 0) const {
    return apex_ + range_m * forward_ + lateral_m * left_;
  }
  void AddRock(long long id, const Eigen::Vector2d& xy, double height_m) {
    rocks_.push_back({.id = id, .x_m = xy.x(), .y_m = xy.y(), .diameter_m = 0.3, .height_m = height_m});
  }
  // A detected object: 2 x 2 cells of certain occupancy at xy (above min_obstacle_cells = 3).
  void AddObject(const Eigen::Vector2d& xy) {
    const int ix = static_cast<int>(std::floor((xy.x() - grid_options_.origin_xy_m.x()) / grid_options_.resolution_m));
    const int iy = static_cast<int>(std::floor((xy.y() - grid_options_.origin_xy_m.y()) / grid_options_.resolution_m));
    grid_->OverlayLogOdds(cv::Rect(ix, iy, 2, 2), cv::Mat(2, 2, CV_32F, cv::Scalar(5.0f)));
  }

  hazard::GridOptions grid_options_;
  std::unique_ptr<hazard::OccupancyGrid> grid_;
  HazardRun run_;
  std::vector<TruthRock> rocks_;
  Eigen::Vector2d apex_, forward_, left_;
};

TEST_F(HazardScoreTest, ObstaclesAboveTheMarginDontCaresBelowItAndFalsePositivesOnSmallRocksOrNothing) {
  AddRock(1, Ahead(4), 0.30);   // obstacle, detected: tp
  AddObject(Ahead(4));
  AddRock(2, Ahead(3, 1.0), 0.25);  // obstacle, missed within 5 m: fn, missed_within_5m
  AddRock(3, Ahead(6), 0.17);   // don't-care, detected: counts neither way
  AddObject(Ahead(6));
  AddRock(4, Ahead(7, -1.5), 0.18);  // don't-care, missed: neither way
  AddRock(5, Ahead(8), 0.10);   // below the threshold, detected: fp
  AddObject(Ahead(8));
  AddObject(Ahead(5, 1.5));     // on nothing: fp
  AddRock(6, Ahead(-5), 0.50);  // behind the camera, outside every field of view, detected
  AddObject(Ahead(-5));

  HazardEvalOptions options;  // threshold: the run's 0.15 m; don't-care margin 0.05 m
  const HazardEvaluation e = ScoreHazard(run_, rocks_, options);
  EXPECT_DOUBLE_EQ(e.dont_care_m, 0.05);
  EXPECT_EQ(e.object.tp, 1);
  EXPECT_EQ(e.object.fn, 1);
  EXPECT_EQ(e.object.fp, 2);
  EXPECT_EQ(e.object.dont_care, 2);
  EXPECT_EQ(e.object.missed_within_5m, 1);
  EXPECT_NEAR(e.object.precision, 1.0 / 3, 1e-12);
  EXPECT_NEAR(e.object.recall, 0.5, 1e-12);
  const double b2 = 1.5 * 1.5, p = 1.0 / 3, r = 0.5;
  EXPECT_NEAR(e.object.f_beta, (1 + b2) * p * r / (b2 * p + r), 1e-12);

  // Strict: every rock above 0.15 m inside the field of view is an obstacle (1-4); precision over
  // the 5 objects, of which 3 hit a rock above the threshold (rock 6 counts though out of view).
  EXPECT_EQ(e.truth_rocks, 4);
  EXPECT_EQ(e.obstacles, 5);
  EXPECT_EQ(e.strict.tp, 2);
  EXPECT_EQ(e.strict.fn, 2);
  EXPECT_EQ(e.strict.fp, 2);
  EXPECT_EQ(e.strict.dont_care, 0);
  EXPECT_EQ(e.strict.missed_within_5m, 1);
  EXPECT_NEAR(e.strict.precision, 3.0 / 5, 1e-12);
  EXPECT_NEAR(e.strict.recall, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(e.strict.f_beta, e.f_beta);

  // Without the margin the two rules agree on which rocks are obstacles: rocks 3 and 4 become
  // obstacles (3 found, 4 missed at 7 m).
  options.dont_care_m = 0;
  const HazardEvaluation no_margin = ScoreHazard(run_, rocks_, options);
  EXPECT_EQ(no_margin.object.tp, 2);
  EXPECT_EQ(no_margin.object.fn, 2);
  EXPECT_EQ(no_margin.object.dont_care, 0);
  EXPECT_EQ(no_margin.object.missed_within_5m, 1);
}

TEST_F(HazardScoreTest, ABadMarginOrRangeIsAnInputError) {
  HazardEvalOptions options;
  options.dont_care_m = -0.01;
  EXPECT_THROW(ScoreHazard(run_, rocks_, options), InputError);
  options.dont_care_m = NAN;
  EXPECT_THROW(ScoreHazard(run_, rocks_, options), InputError);
  options.dont_care_m = 0.05;
  options.obstacle_range_m = 0;
  EXPECT_THROW(ScoreHazard(run_, rocks_, options), InputError);
}

TEST_F(HazardScoreTest, NoObstacleAndNoDetectionScoresZeroWithoutDividingByZero) {
  const HazardEvaluation e = ScoreHazard(run_, rocks_, HazardEvalOptions{});
  EXPECT_EQ(e.object.tp + e.object.fp + e.object.fn, 0);
  EXPECT_EQ(e.object.f_beta, 0);
  EXPECT_FALSE(std::isnan(e.object.precision));
}

}  // namespace
}  // namespace rovernav::eval
