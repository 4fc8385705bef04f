// Depth to points, the 2.5D elevation map and the anytime budget.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stereo/anytime.h"
#include "stereo/points.h"

namespace rovernav::stereo {
namespace {

PinholeIntrinsics Camera() {
  PinholeIntrinsics c;
  c.width = 8, c.height = 6, c.fx = c.fy = 10, c.cx = 3.5, c.cy = 2.5;
  return c;
}

TEST(PointsFromDepth, BackProjectsFiniteDepthsInRange) {
  cv::Mat depth(6, 8, CV_32F, cv::Scalar(2.f));
  depth.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  depth.at<float>(1, 1) = 9.f;  // beyond max_depth_m
  const std::vector<DepthPoint> points = PointsFromDepth(depth, Camera(), cv::Mat(), 0.0, 5.0);
  ASSERT_EQ(points.size(), 46u);
  for (const DepthPoint& p : points) {
    EXPECT_DOUBLE_EQ(p.p.z(), 2.0);
    EXPECT_NEAR(p.p.x(), (p.u - 3.5) / 10 * 2, 1e-12);
    EXPECT_NEAR(p.p.y(), (p.v - 2.5) / 10 * 2, 1e-12);
  }
  EXPECT_EQ(PointsFromDepth(depth, Camera(), cv::Mat(), 0, 5, 2).size(), 11u);  // 12 sampled, one NaN
}

TEST(ElevationMap, MinMaxMeanPerCellAndRegionClipping) {
  std::vector<DepthPoint> points;
  auto add = [&](double x, double y, double z) { points.push_back({Eigen::Vector3d(x, y, z), 1.f, 0, 0}); };
  add(1.01, 0.01, 0.10);
  add(1.02, 0.02, 0.30);
  add(1.03, 0.04, 0.20);   // same 5 cm cell
  add(2.01, -0.49, -0.1);  // another cell
  add(5.0, 0.0, 1.0);      // beyond 4 m range
  add(1.0, 1.9, 1.0);      // outside the 120 degree sector (62 degrees off axis)
  add(-0.5, 0.0, 1.0);     // behind
  ElevationMapOptions o;
  o.cell_size_m = 0.05, o.min_x_m = 0, o.max_x_m = 4, o.min_y_m = -2, o.max_y_m = 2;
  const ElevationMap map = BuildElevationMap(points, o);
  EXPECT_EQ(map.cols(), 80);
  EXPECT_EQ(map.rows(), 80);
  EXPECT_EQ(map.points_used, 4);
  EXPECT_EQ(map.filled_cells, 2);
  const int row = static_cast<int>((2 - 0.01) / 0.05), col = static_cast<int>(1.01 / 0.05);
  EXPECT_EQ(map.count.at<int>(row, col), 3);
  EXPECT_FLOAT_EQ(map.min_height_m.at<float>(row, col), 0.1f);
  EXPECT_FLOAT_EQ(map.max_height_m.at<float>(row, col), 0.3f);
  EXPECT_NEAR(map.mean_height_m.at<float>(row, col), 0.2f, 1e-6);
  const Eigen::Vector2d centre = map.CellCentre(row, col);
  EXPECT_NEAR(centre.x(), 1.025, 1e-12);
  EXPECT_NEAR(centre.y(), 0.025, 1e-12);
  EXPECT_TRUE(std::isnan(map.mean_height_m.at<float>(0, 0)));
  o.cell_size_m = 0;
  EXPECT_NE(o.Validate(), "");
  EXPECT_THROW(BuildElevationMap(points, o), std::invalid_argument);
}

// Cropped to the cells that hold points: the same cells at the same (x, y), empty margins gone.
TEST(ElevationMap, CropKeepsEveryCoveredCellWhereItWas) {
  std::vector<DepthPoint> points;
  auto add = [&](double x, double y, double z) { points.push_back({Eigen::Vector3d(x, y, z), 1.f, 0, 0}); };
  add(1.01, 0.01, 0.10);
  add(1.03, 0.04, 0.20);
  add(2.01, -0.49, -0.1);
  add(1.51, 0.91, 0.4);
  ElevationMapOptions o;
  o.cell_size_m = 0.05, o.min_x_m = 0, o.max_x_m = 4, o.min_y_m = -2, o.max_y_m = 2;
  const ElevationMap full = BuildElevationMap(points, o);
  const ElevationMap crop = CropToCoveredCells(full);
  // Columns 20..40 (x 1.00-2.05 m), rows 21..49 (y 0.95 down to -0.50 m).
  EXPECT_EQ(crop.cols(), 21);
  EXPECT_EQ(crop.rows(), 29);
  EXPECT_NEAR(crop.min_x_m, 1.0, 1e-12);
  EXPECT_NEAR(crop.max_y_m, 0.95, 1e-12);
  EXPECT_EQ(crop.filled_cells, full.filled_cells);
  EXPECT_EQ(crop.points_used, full.points_used);
  int covered = 0;
  for (int r = 0; r < full.rows(); ++r) {
    for (int c = 0; c < full.cols(); ++c) {
      if (full.count.at<int>(r, c) == 0) continue;
      ++covered;
      const Eigen::Vector2d centre = full.CellCentre(r, c);
      const int cr = static_cast<int>(std::floor((crop.max_y_m - centre.y()) / crop.cell_size_m));
      const int cc = static_cast<int>(std::floor((centre.x() - crop.min_x_m) / crop.cell_size_m));
      ASSERT_TRUE(cr >= 0 && cc >= 0 && cr < crop.rows() && cc < crop.cols());
      EXPECT_EQ(crop.count.at<int>(cr, cc), full.count.at<int>(r, c));
      EXPECT_EQ(crop.mean_height_m.at<float>(cr, cc), full.mean_height_m.at<float>(r, c));
      EXPECT_EQ(crop.min_height_m.at<float>(cr, cc), full.min_height_m.at<float>(r, c));
      EXPECT_EQ(crop.max_height_m.at<float>(cr, cc), full.max_height_m.at<float>(r, c));
      EXPECT_TRUE(crop.CellCentre(cr, cc).isApprox(centre, 1e-12));
    }
  }
  EXPECT_EQ(covered, 3);
  EXPECT_EQ(cv::countNonZero(crop.count > 0), covered);

  // No points: the centre cell, empty.
  const ElevationMap none = CropToCoveredCells(BuildElevationMap({}, o));
  EXPECT_EQ(none.rows(), 1);
  EXPECT_EQ(none.cols(), 1);
  EXPECT_EQ(none.filled_cells, 0);
  EXPECT_TRUE(std::isnan(none.mean_height_m.at<float>(0, 0)));
  EXPECT_NEAR(none.min_x_m, 2.0, 1e-12);
  EXPECT_NEAR(none.max_y_m, 0.0, 1e-12);
}

TEST(ElevationMap, TransformedPointsOfAPlaneGiveItsHeight) {
  // A flat ground 1 m below a camera pitched down 30 degrees: the map (x forward, z up) is flat.
  const double t = 30 * M_PI / 180;
  Eigen::Matrix3d R_map_camera;  // camera x right, y down, z forward -> map x forward, y left, z up
  R_map_camera << 0, -std::sin(t), std::cos(t), -1, 0, 0, 0, -std::cos(t), -std::sin(t);
  Rigid3d T_map_camera = Rigid3d::Identity();
  T_map_camera.linear() = R_map_camera;
  T_map_camera.translation() = Eigen::Vector3d(0, 0, 1.0);
  PinholeIntrinsics camera;
  camera.width = 64, camera.height = 48, camera.fx = camera.fy = 50, camera.cx = 31.5, camera.cy = 23.5;
  cv::Mat depth(48, 64, CV_32F);
  const Eigen::Vector3d up_camera = R_map_camera.transpose() * Eigen::Vector3d::UnitZ();
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const Eigen::Vector3d r((u - 31.5) / 50, (v - 23.5) / 50, 1);
      depth.at<float>(v, u) = static_cast<float>(-1.0 / up_camera.dot(r));
    }
  }
  std::vector<DepthPoint> points = PointsFromDepth(depth, camera, cv::Mat(), 0, 10);
  TransformPoints(T_map_camera, &points);
  ElevationMapOptions o;
  o.cell_size_m = 0.05;
  const ElevationMap map = BuildElevationMap(points, o);
  ASSERT_GT(map.filled_cells, 50);
  for (int r = 0; r < map.rows(); ++r) {
    for (int c = 0; c < map.cols(); ++c) {
      if (map.count.at<int>(r, c) > 0) {
        EXPECT_NEAR(map.mean_height_m.at<float>(r, c), 0.0, 1e-5);
      }
    }
  }
}

TEST(Anytime, BudgetPicksResolutionThenPlanes) {
  SweepOptions base;
  base.num_planes = 128;
  const cv::Size size(1024, 1024);
  const AnytimeModel model;
  const SweepOptions generous = AnytimeOptionsForBudget(1e6, size, base);
  EXPECT_EQ(generous.pyramid_level, 0);
  EXPECT_EQ(generous.num_planes, 128);
  double previous_s = 1e18;
  int previous_level = -1;
  for (const double budget_s : {100.0, 3.0, 0.5, 0.05, 1e-4}) {
    const SweepOptions o = AnytimeOptionsForBudget(budget_s, size, base, model);
    EXPECT_EQ(o.Validate(), "");
    EXPECT_GE(o.pyramid_level, previous_level);
    const double predicted = PredictSweepSeconds(o, size, model);
    EXPECT_LE(predicted, previous_s);
    if (o.num_planes > model.min_planes) {
      EXPECT_LE(predicted, budget_s);
    }
    previous_s = predicted, previous_level = o.pyramid_level;
  }
  const SweepOptions tiny = AnytimeOptionsForBudget(1e-6, size, base, model);
  EXPECT_EQ(tiny.pyramid_level, 4);
  EXPECT_EQ(tiny.num_planes, model.min_planes);
  EXPECT_THROW(AnytimeOptionsForBudget(0, size, base), std::invalid_argument);
}

// The refinement costs time, so a budget that fits the plain sweep picks a coarser one with it.
TEST(Anytime, RefinementCountsAgainstTheBudget) {
  SweepOptions plain;
  plain.num_planes = 128;
  SweepOptions refined = plain;
  refined.refine_step_px = 0.5;
  const cv::Size size(1024, 1024);
  const AnytimeModel model;
  EXPECT_NEAR(PredictSweepSeconds(refined, size, model), model.refinement_factor * PredictSweepSeconds(plain, size, model),
              1e-12);
  const double budget_s = 1.1 * PredictSweepSeconds(plain, size, model);  // plain fits, refined does not
  EXPECT_EQ(AnytimeOptionsForBudget(budget_s, size, plain, model).pyramid_level, 0);
  const SweepOptions chosen = AnytimeOptionsForBudget(budget_s, size, refined, model);
  EXPECT_GT(chosen.pyramid_level, 0);
  EXPECT_LE(PredictSweepSeconds(chosen, size, model), budget_s);
  AnytimeModel bad = model;
  bad.refinement_factor = 0.5;
  EXPECT_THROW(AnytimeOptionsForBudget(1.0, size, refined, bad), std::invalid_argument);
}

// The left-right check sweeps twice (SweepWorkload counts both), and so does the prediction.
TEST(Anytime, LeftRightCheckCountsItsSecondSweep) {
  SweepOptions one;
  one.num_planes = 128;
  one.left_right_check = false;
  SweepOptions both = one;
  both.left_right_check = true;
  const cv::Size size(1024, 1024);
  const AnytimeModel model;
  EXPECT_NEAR(PredictSweepSeconds(both, size, model), 2 * PredictSweepSeconds(one, size, model), 1e-12);
  EXPECT_NEAR(PredictSweepSeconds(one, size, model), model.seconds_per_pixel_plane_warped * 1024 * 1024 * 128,
              1e-12);
}

}  // namespace
}  // namespace rovernav::stereo
