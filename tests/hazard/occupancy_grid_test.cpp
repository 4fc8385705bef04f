#include "hazard/occupancy_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/synthetic_stereo.h"
#include "core/error.h"

namespace rovernav::hazard {
namespace {

// The grid keeps log-odds at float32 precision (as the store does): analytic values agree to this.
constexpr double kFloat = 1e-6;

// 20 x 20 m grid centred on the site origin; rover at the origin facing east (body x = site x).
GridOptions SmallGrid() {
  GridOptions o;
  o.origin_xy_m = Eigen::Vector2d(-10, -10);
  o.width_cells = 200;
  o.height_cells = 200;
  o.c_nd = 0.4;            // the hand-computed values below
  o.height_sigma_m = 0;    // the paper's hard switch between Eqs. 10 and 11 ...
  o.height_bias_m = 0;     // ... on the heights as measured
  o.min_obstacle_cells = 1;  // the paper's obstacle map: every cell above the threshold
  return o;
}

ObstacleCandidate Candidate(const Eigen::Vector2d& xy, double height_m, double c_h) {
  ObstacleCandidate c;
  c.position_site = Eigen::Vector3d(xy.x(), xy.y(), height_m / 2);
  c.height_m = height_m;
  c.c_h = c_h;
  c.radius_m = 0;  // the min footprint (5 cm) covers the centroid's cell only
  return c;
}

FrameDetections Frame(std::vector<ObstacleCandidate> candidates) {
  FrameDetections d;
  d.candidates = std::move(candidates);
  return d;
}

GridCell CellAt(const OccupancyGrid& grid, double x, double y) {
  GridCell cell;
  EXPECT_TRUE(grid.CellOf(Eigen::Vector2d(x, y), &cell));
  return cell;
}

TEST(OccupancyGrid, LogOddsFollowEqs9To13OnHandComputedCells) {
  const StereoRig rig = testing::MastRig();
  OccupancyGrid grid(SmallGrid());
  const Rigid3d pose = Rigid3d::Identity();
  const GridCell tall = CellAt(grid, 3.05, 0.05), low = CellAt(grid, 4.05, 0.05), empty = CellAt(grid, 5.05, 0.55);
  const auto c1 = Candidate(grid.CellCenter(tall.ix, tall.iy), 0.30, 0.6);  // Eq. 10: p = 0.8
  const auto c2 = Candidate(grid.CellCenter(low.ix, low.iy), 0.05, 0.5);    // Eq. 11: p = 0.25
  const GridUpdate u = grid.Update(Frame({c1, c2}), pose, rig);
  EXPECT_EQ(u.cells_obstacle, 1);
  EXPECT_EQ(u.cells_free_detection, 1);
  EXPECT_EQ(u.cells_in_fov, u.cells_obstacle + u.cells_free_detection + u.cells_no_detection);
  EXPECT_EQ(u.candidates_outside_fov, 0);
  EXPECT_NEAR(grid.LogOdds(tall.ix, tall.iy), std::log(0.8 / 0.2), kFloat);
  EXPECT_NEAR(grid.LogOdds(low.ix, low.iy), std::log(0.25 / 0.75), kFloat);
  EXPECT_NEAR(grid.LogOdds(empty.ix, empty.iy), std::log(0.4 / 0.6), kFloat);  // Eq. 12, c_nd = 0.4
  grid.Update(Frame({c1}), pose, rig);
  EXPECT_NEAR(grid.LogOdds(tall.ix, tall.iy), 2 * std::log(4.0), kFloat);
  EXPECT_NEAR(grid.LogOdds(low.ix, low.iy), std::log(1.0 / 3) + std::log(2.0 / 3), kFloat);
  EXPECT_NEAR(grid.Probability(tall.ix, tall.iy), 16.0 / 17.0, kFloat);

  // With a prior p(m_i) = 0.3 the "- l(m_i)" term of Eq. 13 shows: l starts at l0 and one
  // detection gives l0 + log(4) - l0.
  GridOptions options = SmallGrid();
  options.prior_probability = 0.3;
  OccupancyGrid prior_grid(options);
  EXPECT_NEAR(prior_grid.LogOdds(tall.ix, tall.iy), std::log(0.3 / 0.7), kFloat);
  prior_grid.Update(Frame({c1}), pose, rig);
  EXPECT_NEAR(prior_grid.LogOdds(tall.ix, tall.iy), std::log(4.0), kFloat);
  EXPECT_NEAR(prior_grid.LogOdds(empty.ix, empty.iy), std::log(0.4 / 0.6), kFloat);
}

// With the height's error sigma, a candidate votes (1 + c erf((h - H) / (sqrt(2) sigma))) / 2:
// Eq. 10 / 11 far from the threshold, no evidence at it.
TEST(OccupancyGrid, HeightErrorSoftensTheVoteNearTheThreshold) {
  const StereoRig rig = testing::MastRig();
  GridOptions options = SmallGrid();
  options.height_sigma_m = 0.02;
  OccupancyGrid grid(options);
  const GridCell above = CellAt(grid, 3.05, 0.05), at = CellAt(grid, 4.05, 0.05), below = CellAt(grid, 5.05, 0.05),
                 far_above = CellAt(grid, 6.05, 0.05);
  auto candidate = [&](const GridCell& cell, double height_m) {
    return Candidate(grid.CellCenter(cell.ix, cell.iy), height_m, 0.6);
  };
  grid.Update(Frame({candidate(above, 0.17), candidate(at, 0.15), candidate(below, 0.13), candidate(far_above, 0.40)}),
              Rigid3d::Identity(), rig);
  const double s = std::erf(0.02 / (std::sqrt(2.0) * 0.02));  // one sigma: 0.6827
  EXPECT_NEAR(grid.LogOdds(above.ix, above.iy), LogOddsOf((1 + 0.6 * s) / 2), kFloat);
  EXPECT_NEAR(grid.LogOdds(below.ix, below.iy), LogOddsOf((1 - 0.6 * s) / 2), kFloat);
  EXPECT_NEAR(grid.LogOdds(at.ix, at.iy), 0.0, kFloat);  // p = 1/2: neither hazard nor free
  EXPECT_NEAR(grid.LogOdds(far_above.ix, far_above.iy), std::log(0.8 / 0.2), kFloat);  // Eq. 10
  options.height_sigma_m = -0.01;
  EXPECT_THROW(OccupancyGrid{options}, InputError);
}

// The bias moves the switch: with 1 cm added, a 14.5 cm measurement is a hazard (Eq. 10) and a
// 13.5 cm one is not (Eq. 11); without it both vote free.
TEST(OccupancyGrid, HeightBiasIsAddedBeforeTheThreshold) {
  const StereoRig rig = testing::MastRig();
  for (const double bias_m : {0.0, 0.01}) {
    GridOptions options = SmallGrid();
    options.height_bias_m = bias_m;
    OccupancyGrid grid(options);
    const GridCell a = CellAt(grid, 3.05, 0.05), b = CellAt(grid, 4.05, 0.05);
    grid.Update(Frame({Candidate(grid.CellCenter(a.ix, a.iy), 0.145, 0.6),
                       Candidate(grid.CellCenter(b.ix, b.iy), 0.135, 0.6)}),
                Rigid3d::Identity(), rig);
    EXPECT_NEAR(grid.LogOdds(a.ix, a.iy), bias_m > 0 ? std::log(0.8 / 0.2) : std::log(0.2 / 0.8), kFloat) << bias_m;
    EXPECT_NEAR(grid.LogOdds(b.ix, b.iy), std::log(0.2 / 0.8), kFloat) << bias_m;
  }
  GridOptions bad = SmallGrid();
  bad.height_bias_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(OccupancyGrid{bad}, InputError);
}

TEST(OccupancyGrid, FalsePositiveSeenOnceLeavesTheObstacleMap) {
  const StereoRig rig = testing::MastRig();
  OccupancyGrid grid(SmallGrid());
  const GridCell cell = CellAt(grid, 4.05, -0.45);
  grid.Update(Frame({Candidate(grid.CellCenter(cell.ix, cell.iy), 0.4, 0.9)}), Rigid3d::Identity(), rig);
  auto in_map = [&] {
    for (const GridCell& c : grid.ObstacleCells()) {
      if (c.ix == cell.ix && c.iy == cell.iy) return true;
    }
    return false;
  };
  ASSERT_TRUE(in_map());
  EXPECT_EQ(grid.ObstacleCells().size(), 1u);
  // log(19) + k log(2/3) < log(0.7/0.3) first for k = 6.
  const int needed = static_cast<int>(std::ceil((std::log(19.0) - std::log(7.0 / 3)) / -std::log(2.0 / 3)));
  ASSERT_EQ(needed, 6);
  for (int k = 1; k <= needed; ++k) {
    grid.Update(Frame({}), Rigid3d::Identity(), rig);
    EXPECT_EQ(in_map(), k < needed) << "after " << k << " empty observations";
  }
  EXPECT_TRUE(grid.ObstacleCells().empty());
}

TEST(OccupancyGrid, ObstacleGroupsSmallerThanTheMinimumAreSpeckle) {
  // One tall candidate on a single cell, one with a 0.2 m footprint (13 cells): with the default
  // minimum of 3 cells only the second is on the obstacle map; the lone cell is unknown in the
  // map_server image (above the occupancy threshold, but not an obstacle).
  const StereoRig rig = testing::MastRig();
  GridOptions options = SmallGrid();
  options.min_obstacle_cells = GridOptions{}.min_obstacle_cells;
  ASSERT_EQ(options.min_obstacle_cells, 3);
  OccupancyGrid grid(options);
  const GridCell lone = CellAt(grid, 3.05, -0.95), wide = CellAt(grid, 5.05, 0.55);
  ObstacleCandidate big = Candidate(grid.CellCenter(wide.ix, wide.iy), 0.4, 0.9);
  big.radius_m = 0.2;
  grid.Update(Frame({Candidate(grid.CellCenter(lone.ix, lone.iy), 0.4, 0.9), big}), Rigid3d::Identity(), rig);
  ASSERT_GT(grid.Probability(lone.ix, lone.iy), options.occupancy_threshold);
  const std::vector<GridCell> cells = grid.ObstacleCells();
  EXPECT_EQ(cells.size(), 13u);
  for (const GridCell& c : cells) EXPECT_LE((grid.CellCenter(c.ix, c.iy) - grid.CellCenter(wide.ix, wide.iy)).norm(), 0.2 + 1e-9);
  const cv::Mat mask = grid.ObstacleMask();
  EXPECT_EQ(mask.at<std::uint8_t>(lone.iy, lone.ix), 0);
  EXPECT_EQ(mask.at<std::uint8_t>(wide.iy, wide.ix), 1);
  const cv::Mat trinary = grid.ToMapServerImage();
  EXPECT_EQ(trinary.at<std::uint8_t>(grid.height() - 1 - lone.iy, lone.ix), 205);
  EXPECT_EQ(trinary.at<std::uint8_t>(grid.height() - 1 - wide.iy, wide.ix), 0);
  // The paper's map (1): both.
  options.min_obstacle_cells = 1;
  OccupancyGrid paper(options);
  paper.Update(Frame({Candidate(paper.CellCenter(lone.ix, lone.iy), 0.4, 0.9), big}), Rigid3d::Identity(), rig);
  EXPECT_EQ(paper.ObstacleCells().size(), 14u);
  options.min_obstacle_cells = 0;
  EXPECT_NE(options.Validate().find("min_obstacle_cells"), std::string::npos);
}

// The one in-view test of the grid and of eval hazard: edges and corners are in, either winding.
TEST(OccupancyGrid, InFieldOfViewHoldsTheTriangleAndItsEdges) {
  const std::vector<Eigen::Vector2d> fov = {{0, 0}, {4, 2}, {4, -2}};
  const std::vector<Eigen::Vector2d> reversed = {{0, 0}, {4, -2}, {4, 2}};
  for (const auto& t : {fov, reversed}) {
    EXPECT_TRUE(OccupancyGrid::InFieldOfView(t, {2, 0}));
    EXPECT_TRUE(OccupancyGrid::InFieldOfView(t, {0, 0})) << "the apex";
    EXPECT_TRUE(OccupancyGrid::InFieldOfView(t, {4, 1})) << "the far edge";
    EXPECT_TRUE(OccupancyGrid::InFieldOfView(t, {2, 1})) << "a side";
    EXPECT_FALSE(OccupancyGrid::InFieldOfView(t, {4.01, 0})) << "beyond the far edge";
    EXPECT_FALSE(OccupancyGrid::InFieldOfView(t, {2, 1.01})) << "beside a side";
    EXPECT_FALSE(OccupancyGrid::InFieldOfView(t, {-0.01, 0})) << "behind the apex";
  }
}

TEST(OccupancyGrid, CellsOutsideTheFieldOfViewNeverChange) {
  const StereoRig rig = testing::MastRig();
  const GridOptions options = SmallGrid();
  OccupancyGrid grid(options);
  std::vector<Rigid3d> poses;
  for (double yaw : {0.0, 0.3}) {
    poses.push_back(MakeRigid(Eigen::Vector3d(-1.0, 0.5, 0.0),
                              Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))));
  }
  // A detection behind the rover and one 10.7 m ahead (beyond the 10 m triangle) are ignored.
  const auto behind = Candidate(Eigen::Vector2d(-3, 0.5), 0.5, 0.9);
  const auto far = Candidate(Eigen::Vector2d(9.7, 0.5), 0.5, 0.9);
  for (const Rigid3d& pose : poses) {
    const GridUpdate u = grid.Update(Frame({behind, far}), pose, rig);
    EXPECT_EQ(u.candidates_outside_fov, 2);
    EXPECT_EQ(u.cells_obstacle, 0);
    EXPECT_GT(u.cells_no_detection, 1000);
  }
  int outside = 0, inside = 0;
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      const Eigen::Vector2d p = grid.CellCenter(ix, iy);
      bool in_any = false;
      for (const Rigid3d& pose : poses) {
        const auto t = OccupancyGrid::FieldOfView(pose, rig, options.fov_depth_m);
        const auto side = [&](int a, int b) {
          return (t[b] - t[a]).x() * (p - t[a]).y() - (t[b] - t[a]).y() * (p - t[a]).x();
        };
        in_any |= (side(0, 1) >= 0 && side(1, 2) >= 0 && side(2, 0) >= 0) ||
                  (side(0, 1) <= 0 && side(1, 2) <= 0 && side(2, 0) <= 0);
      }
      if (in_any) {
        ++inside;
        EXPECT_TRUE(grid.Observed(ix, iy));
        EXPECT_LT(grid.LogOdds(ix, iy), 0);
      } else {
        ++outside;
        ASSERT_FALSE(grid.Observed(ix, iy)) << ix << "," << iy;
        ASSERT_EQ(grid.LogOdds(ix, iy), 0.0) << ix << "," << iy;
      }
    }
  }
  EXPECT_GT(outside, 30000);
  EXPECT_GT(inside, 2000);
  // The triangle is 10 m deep: 9.5 m ahead observed, 10.5 m not (pose 0 faces east from x = -1).
  EXPECT_TRUE(grid.Observed(CellAt(grid, 8.45, 0.55).ix, CellAt(grid, 8.45, 0.55).iy));
  EXPECT_FALSE(grid.Observed(CellAt(grid, 9.55, 0.55).ix, CellAt(grid, 9.55, 0.55).iy));
}

TEST(OccupancyGrid, ProbabilityImageIsNorthUpWithUnknown205) {
  const StereoRig rig = testing::MastRig();
  OccupancyGrid grid(SmallGrid());
  // Rover facing north: only the northern half gets observed.
  const Rigid3d pose = MakeRigid(Eigen::Vector3d::Zero(),
                                 Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())));
  const GridCell cell = CellAt(grid, 0.05, 3.05);
  grid.Update(Frame({Candidate(grid.CellCenter(cell.ix, cell.iy), 0.4, 0.9)}), pose, rig);
  const cv::Mat image = grid.ToProbabilityImage();
  ASSERT_EQ(image.type(), CV_8U);
  ASSERT_EQ(image.rows, 200);
  EXPECT_EQ(image.at<std::uint8_t>(199, 100), 205);  // south: never observed
  EXPECT_EQ(image.at<std::uint8_t>(200 - 1 - cell.iy, cell.ix), std::lround(254 * 0.95));
  EXPECT_EQ(image.at<std::uint8_t>(200 - 1 - CellAt(grid, 0.05, 5.05).iy, cell.ix), std::lround(254 * 0.4));
  const cv::Mat trinary = grid.ToMapServerImage();
  EXPECT_EQ(trinary.at<std::uint8_t>(200 - 1 - cell.iy, cell.ix), 0);
  EXPECT_EQ(trinary.at<std::uint8_t>(199, 100), 205);
  EXPECT_EQ(grid.resolution_m(), 0.1);
  EXPECT_EQ(grid.origin_xy_m(), Eigen::Vector2d(-10, -10));
}

TEST(OccupancyGrid, DetectorOutputUpdatesTheCellsOfTheBox) {
  const StereoRig rig = testing::MastRig();
  const Rigid3d pose = Rigid3d::Identity();
  const testing::SyntheticBox box{Eigen::Vector2d(3.0, 0.2), Eigen::Vector2d(0.4, 0.4), 0.3};
  cv::Mat left, right;
  testing::RenderBoxPair(rig, pose, {box}, &left, &right);
  const FrameDetections detections = ObstacleDetector(rig, DetectorOptions{}).Detect(left, right, pose);
  OccupancyGrid grid(SmallGrid());
  for (int i = 0; i < 3; ++i) grid.Update(detections, pose, rig);
  const std::vector<GridCell> cells = grid.ObstacleCells();
  ASSERT_FALSE(cells.empty());
  for (const GridCell& c : cells) {
    EXPECT_LT((grid.CellCenter(c.ix, c.iy) - box.center_xy_m).norm(), 0.6);
  }
}

TEST(OccupancyGrid, ValidateErrors) {
  EXPECT_EQ(GridOptions{}.Validate(), "");
  auto invalid = [](auto mutate) {
    GridOptions o;
    mutate(o);
    return !o.Validate().empty();
  };
  EXPECT_TRUE(invalid([](GridOptions& o) { o.resolution_m = 0; }));
  EXPECT_TRUE(invalid([](GridOptions& o) { o.c_nd = 0.6; }));
  EXPECT_TRUE(invalid([](GridOptions& o) { o.width_cells = 0; }));
  EXPECT_TRUE(invalid([](GridOptions& o) { o.prior_probability = 1; }));
  EXPECT_TRUE(invalid([](GridOptions& o) { o.occupancy_threshold = 0; }));
  EXPECT_TRUE(invalid([](GridOptions& o) { o.fov_depth_m = -1; }));
  EXPECT_TRUE(invalid([](GridOptions& o) { o.max_footprint_radius_m = 0.01; }));
  EXPECT_TRUE(invalid([](GridOptions& o) { o.origin_xy_m.x() = NAN; }));
  GridOptions bad;
  bad.c_nd = -0.1;
  EXPECT_THROW(OccupancyGrid{bad}, InputError);
}

// What the store keeps per frame: the field-of-view box after the update. Replaying the boxes of
// two frames into a fresh grid gives the same log-odds, bit for bit, and observed cells; so a
// third frame updates both alike (a resumed run continues as an uninterrupted one).
TEST(OccupancyGrid, FieldOfViewCropsReplayIntoTheSameGrid) {
  const StereoRig rig = testing::MastRig();
  OccupancyGrid grid(SmallGrid());
  OccupancyGrid replayed(SmallGrid());
  Rigid3d T = Rigid3d::Identity();
  for (int step = 0; step < 2; ++step) {
    T.translation() = Eigen::Vector3d(0.5 * step, 0, 0);
    grid.Update(Frame({Candidate({3.0 + step, 0.2}, 0.3, 0.9)}), T, rig);
    const cv::Rect box = grid.FieldOfViewCells(T, rig);
    ASSERT_FALSE(box.empty());
    const cv::Mat crop = grid.CropLogOdds(box);
    ASSERT_EQ(crop.type(), CV_32F);
    replayed.OverlayLogOdds(box, crop);
  }
  int observed = 0;
  for (int iy = 0; iy < grid.height(); ++iy)
    for (int ix = 0; ix < grid.width(); ++ix) {
      ASSERT_EQ(grid.Observed(ix, iy), replayed.Observed(ix, iy));
      if (grid.Observed(ix, iy)) {
        ++observed;
        ASSERT_EQ(grid.LogOdds(ix, iy), replayed.LogOdds(ix, iy));
      }
    }
  EXPECT_GT(observed, 1000);
  T.translation() = Eigen::Vector3d(1.0, 0, 0);
  const FrameDetections third = Frame({Candidate({4.5, -0.2}, 0.3, 0.8), Candidate({3.5, 0.3}, 0.05, 0.7)});
  grid.Update(third, T, rig);
  replayed.Update(third, T, rig);
  EXPECT_EQ(cv::norm(grid.LogOddsMat(), replayed.LogOddsMat(), cv::NORM_INF), 0.0);
  EXPECT_EQ(grid.ObstacleCells().size(), replayed.ObstacleCells().size());
  EXPECT_THROW(replayed.OverlayLogOdds(cv::Rect(195, 195, 10, 10), cv::Mat(10, 10, CV_32F)), InputError);
  EXPECT_THROW(replayed.OverlayLogOdds(cv::Rect(0, 0, 10, 10), cv::Mat(10, 10, CV_64F)), InputError);
  // Looking away from the grid: no box.
  T.translation() = Eigen::Vector3d(-30, 0, 0);
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(grid.FieldOfViewCells(T, rig).empty());
}

// The triangle's far corners are imaged: on the ground below a pitched camera they project inside
// the image, within 4 % of its width of the outer columns (the image's footprint on ground below
// the camera is a little wider than the triangle). A level camera's triangle is the classic
// depth x tan(hfov / 2). The triangle of a level camera put on a pitched one (the earlier rule)
// reaches past the image's edge.
TEST(OccupancyGrid, FieldOfViewCornersLieInsideThePitchedCameraImage) {
  const double depth_m = 10;
  for (double pitch_deg : {0.0, 20.0, 35.0}) {
    const StereoRig rig = testing::MastRig(0.12, pitch_deg);
    const Rigid3d T_site_body = MakeRigid(Eigen::Vector3d(2.0, -1.0, 0.0),
                                          Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())));
    const Rigid3d T_site_left = T_site_body * rig.T_body_left;
    const auto fov = OccupancyGrid::FieldOfView(T_site_body, rig, depth_m);
    ASSERT_EQ(fov.size(), 3u);
    EXPECT_LT((fov[0] - T_site_left.translation().head<2>()).norm(), 1e-9);
    const double level_half_width_m = depth_m * (rig.left.cx + 0.5) / rig.left.fx;
    for (int corner : {1, 2}) {
      // The corner on the ground (site z = 0, the camera 1 m above it), in the left image.
      const Eigen::Vector3d p_left = T_site_left.inverse() * Eigen::Vector3d(fov[corner].x(), fov[corner].y(), 0);
      ASSERT_GT(p_left.z(), 0);
      const double u_px = rig.left.fx * p_left.x() / p_left.z() + rig.left.cx;
      const double edge_px = corner == 1 ? -0.5 : rig.left.width - 0.5;
      EXPECT_NEAR(u_px, edge_px, 0.04 * rig.left.width) << pitch_deg;
      EXPECT_TRUE(u_px >= -0.5 - 1e-6 && u_px <= rig.left.width - 0.5 + 1e-6) << pitch_deg << " " << u_px;
      const double half_width_m = (fov[corner] - 0.5 * (fov[1] + fov[2])).norm();
      if (pitch_deg == 0) {
        EXPECT_NEAR(half_width_m, level_half_width_m, 1e-9);
      } else {
        EXPECT_NEAR(half_width_m, level_half_width_m * std::cos(pitch_deg * M_PI / 180), 1e-9);
      }
    }
    if (pitch_deg > 0) {
      // The level rule's far-left corner, put on the same ground, falls outside the image.
      const Eigen::Vector2d mid = 0.5 * (fov[1] + fov[2]);
      const Eigen::Vector2d old_left = mid + level_half_width_m * (fov[1] - mid).normalized();
      const Eigen::Vector3d p_left = T_site_left.inverse() * Eigen::Vector3d(old_left.x(), old_left.y(), 0);
      EXPECT_LT(rig.left.fx * p_left.x() / p_left.z() + rig.left.cx, -0.5) << pitch_deg;
    }
  }
}

}  // namespace
}  // namespace rovernav::hazard
