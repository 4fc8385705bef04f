#include "hazard/obstacle_detector.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/synthetic_stereo.h"
#include "core/error.h"
#include "geometry/transform.h"

namespace rovernav::hazard {
namespace {

using testing::SyntheticBox;

Rigid3d RoverPose() {  // not the identity, so the site-frame conversion is exercised
  return MakeRigid(Eigen::Vector3d(2.0, -1.0, 0.0),
                   Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())));
}

// The obstacle candidate nearest to xy, or nullptr.
const ObstacleCandidate* Nearest(const FrameDetections& d, const Eigen::Vector2d& xy) {
  const ObstacleCandidate* best = nullptr;
  for (const ObstacleCandidate& c : d.candidates) {
    if (!best || (c.position_site.head<2>() - xy).norm() < (best->position_site.head<2>() - xy).norm()) best = &c;
  }
  return best;
}

DetectorOptions Options(bool dense) {
  DetectorOptions o;
  o.dense.enabled = dense;
  return o;
}

// The box at 3 m through the dense path (default) and the paper's corner path (2.2.2).
class BoxAt3m : public ::testing::TestWithParam<bool> {};

TEST_P(BoxAt3m, KnownHeightWithin2cm) {
  const bool dense = GetParam();
  const StereoRig rig = testing::MastRig();
  const Rigid3d T_site_body = RoverPose();
  // 3 m ahead of the left camera along the rover's heading.
  const Eigen::Vector3d ahead = T_site_body * Eigen::Vector3d(3.0, 0.0, 0.0);
  for (double height_m : {0.2, 0.35}) {
    const SyntheticBox box{ahead.head<2>(), Eigen::Vector2d(0.4, 0.4), height_m};
    cv::Mat left, right;
    testing::RenderBoxPair(rig, T_site_body, {box}, &left, &right);
    const ObstacleDetector detector(rig, Options(dense));
    const FrameDetections detections = detector.Detect(left, right, T_site_body);
    const ObstacleCandidate* c = Nearest(detections, box.center_xy_m);
    ASSERT_NE(c, nullptr);
    RecordProperty("height_error_m_" + std::to_string(height_m), std::to_string(c->height_m - height_m));
    EXPECT_NEAR(c->height_m, height_m, 0.02) << "n_points " << c->n_points;
    EXPECT_LT((c->position_site.head<2>() - box.center_xy_m).norm(), 0.35);
    EXPECT_NEAR(c->median_depth_m, 3.1, 0.4);
    EXPECT_GT(c->n_points, 10);
    EXPECT_GT(c->c_h, 0.3);
    EXPECT_LE(c->c_h, 1.0);
    EXPECT_NEAR(c->c_h, HarmonicConfidence(c->c_md, c->c_std, c->c_v), 1e-12);
    EXPECT_GT(c->ncc, 0.5);
    const Workload& w = detections.workload;
    EXPECT_EQ(w.pixels_filtered, 512 * 384);
    EXPECT_GE(w.boxes, 1);
    EXPECT_GE(w.boxes_matched, 1);
    EXPECT_GT(w.template_match_area_px, 0);
    EXPECT_GT(w.template_match_ops, w.template_match_area_px);
    if (dense) {
      EXPECT_GT(w.disparity_ops, 0);
      EXPECT_EQ(w.descriptors, 0);  // no FAST + SIFT on the dense path
      EXPECT_GT(w.points_triangulated, 100);
    } else {
      EXPECT_EQ(w.disparity_ops, 0);
      EXPECT_GE(w.fast_corners, w.descriptors);
      EXPECT_GT(w.pairs_compared, w.matches);
      EXPECT_GE(w.matches, w.points_triangulated);
    }
  }
}

// The semi-global matcher (dense.matcher sgbm, issue 28) in place of block matching: the same box
// heights, and flat ground stays low.
TEST(ObstacleDetector, SemiGlobalMatcherGivesTheBoxHeightsAndALowGround) {
  const StereoRig rig = testing::MastRig();
  const Rigid3d T_site_body = RoverPose();
  DetectorOptions o;
  o.dense.matcher = DetectorOptions::Dense::Matcher::kSemiGlobal;
  const ObstacleDetector detector(rig, o);
  const Eigen::Vector3d ahead = T_site_body * Eigen::Vector3d(3.0, 0.0, 0.0);
  for (double height_m : {0.2, 0.35}) {
    const SyntheticBox box{ahead.head<2>(), Eigen::Vector2d(0.4, 0.4), height_m};
    cv::Mat left, right;
    testing::RenderBoxPair(rig, T_site_body, {box}, &left, &right);
    const FrameDetections detections = detector.Detect(left, right, T_site_body);
    const ObstacleCandidate* c = Nearest(detections, box.center_xy_m);
    ASSERT_NE(c, nullptr);
    EXPECT_NEAR(c->height_m, height_m, 0.03) << "n_points " << c->n_points;
    EXPECT_LT((c->position_site.head<2>() - box.center_xy_m).norm(), 0.35);
    EXPECT_GT(detections.workload.disparity_ops, 0);
  }
  cv::Mat left, right;
  testing::RenderBoxPair(rig, T_site_body, {}, &left, &right);
  for (const ObstacleCandidate& c : detector.Detect(left, right, T_site_body).candidates) {
    EXPECT_LT(c.height_m, 0.1) << "at depth " << c.median_depth_m << " m";
  }
  DetectorOptions even = o;
  even.dense.sgbm_block_px = 4;
  EXPECT_EQ(even.Validate(), "dense.sgbm_block_px must be odd and in [1, 11]");
}

TEST_P(BoxAt3m, FlatGroundHasNoTallCandidates) {
  const StereoRig rig = testing::MastRig();
  cv::Mat left, right;
  testing::RenderBoxPair(rig, RoverPose(), {}, &left, &right);
  const FrameDetections detections = ObstacleDetector(rig, Options(GetParam())).Detect(left, right, RoverPose());
  for (const ObstacleCandidate& c : detections.candidates) {
    EXPECT_LT(c.height_m, 0.1) << "at depth " << c.median_depth_m << " m, box " << c.box_left << ", "
                               << c.n_points << " points, c_h " << c.c_h << ", ncc " << c.ncc;
  }
}

INSTANTIATE_TEST_SUITE_P(DenseAndCorners, BoxAt3m, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& info) { return info.param ? "Dense" : "Corners"; });

// Two rocks side by side at 10 m, 0.45 m apart across the line of sight: the dense clusters link
// along the camera's ray by the depth error (0.15 + 0.004 x 100 = 0.55 m) but across it by a few
// pixels' footprint only (0.24 m), so they stay two candidates. Linked isotropically they merge.
TEST(ObstacleDetector, DenseClustersLinkAlongTheRayNotAcrossIt) {
  const StereoRig rig = testing::MastRig();
  // Facing site x, so that the boxes' sides (site-axis aligned) face the camera and the gap across
  // the ray is gap_m.
  const Rigid3d T_site_body = MakeRigid(Eigen::Vector3d(2.0, -1.0, 0.0), Eigen::Quaterniond::Identity());
  const double gap_m = 0.45, width_m = 0.25;
  const double offset_m = 0.5 * (gap_m + width_m);
  const Eigen::Vector2d a = (T_site_body * Eigen::Vector3d(10.0, offset_m, 0.0)).head<2>();
  const Eigen::Vector2d b = (T_site_body * Eigen::Vector3d(10.0, -offset_m, 0.0)).head<2>();
  const Eigen::Vector2d size(width_m, width_m);
  cv::Mat left, right;
  testing::RenderBoxPair(rig, T_site_body, {{a, size, 0.3}, {b, size, 0.3}}, &left, &right);
  // Tall candidates at xy: within 0.15 m across the ray (site y) and 0.6 m along it (site x), where
  // StereoBM's depth at 10 m errs by that much (0.2 px of disparity).
  auto tall_near = [&](const FrameDetections& d, const Eigen::Vector2d& xy) {
    int n = 0;
    for (const ObstacleCandidate& c : d.candidates) {
      const Eigen::Vector2d offset = c.position_site.head<2>() - xy;
      if (c.height_m > 0.15 && std::abs(offset.y()) < 0.15 && std::abs(offset.x()) < 0.6) ++n;
    }
    return n;
  };
  auto describe = [](const FrameDetections& d) {
    std::string text;
    for (const ObstacleCandidate& c : d.candidates) {
      if (c.height_m > 0.1) {
        text += "(" + std::to_string(c.position_site.x()) + ", " + std::to_string(c.position_site.y()) + ") h " +
                std::to_string(c.height_m) + " n " + std::to_string(c.n_points) + "; ";
      }
    }
    return text;
  };
  // The fixed 5 cm elevation threshold: with the range-grown one (0.17 m at 10 m for this 1 m high
  // camera) only the boxes' tops are elevated, too far apart to merge even isotropically.
  DetectorOptions ray_link;
  ray_link.clusters.elevation_sigmas = 0;
  const FrameDetections split = ObstacleDetector(rig, ray_link).Detect(left, right, T_site_body);
  EXPECT_EQ(tall_near(split, a), 1) << describe(split) << " a " << a.transpose();
  EXPECT_EQ(tall_near(split, b), 1) << describe(split) << " b " << b.transpose();
  DetectorOptions isotropic = ray_link;
  isotropic.clusters.link_across_px = 1e6;  // the across-ray link capped by the along-ray one
  const FrameDetections merged = ObstacleDetector(rig, isotropic).Detect(left, right, T_site_body);
  EXPECT_EQ(tall_near(merged, a) + tall_near(merged, b), 0);
  EXPECT_EQ(tall_near(merged, 0.5 * (a + b)), 1) << describe(merged);  // the merged centroid lies between
}

// A rig whose right camera is rotated (not row-aligned): the dense path rectifies the pair first.
TEST(ObstacleDetector, DenseOnUnrectifiedRigWithin2cm) {
  StereoRig rig = testing::MastRig();
  rig.T_right_left.linear() = (Eigen::AngleAxisd(0.6 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.4 * M_PI / 180, Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
  rig.right.cx += 3.0;
  const Rigid3d T_site_body = RoverPose();
  const Eigen::Vector3d ahead = T_site_body * Eigen::Vector3d(3.0, 0.3, 0.0);
  const SyntheticBox box{ahead.head<2>(), Eigen::Vector2d(0.4, 0.4), 0.25};
  cv::Mat left, right;
  testing::RenderBoxPair(rig, T_site_body, {box}, &left, &right);
  const FrameDetections detections = ObstacleDetector(rig, DetectorOptions{}).Detect(left, right, T_site_body);
  const ObstacleCandidate* c = Nearest(detections, box.center_xy_m);
  ASSERT_NE(c, nullptr);
  EXPECT_NEAR(c->height_m, box.height_m, 0.02) << "n_points " << c->n_points;
  EXPECT_LT((c->position_site.head<2>() - box.center_xy_m).norm(), 0.35);
  EXPECT_NEAR(c->median_depth_m, 3.1, 0.4);
}

// hazard --truth-depth: a given z map replaces block matching. The box's height from its exact depth
// is within one sampling stride at 3 m (2 px x 3 m / 450 px = 1.3 cm); the ground's depth map under
// the box's images gives no obstacle, so the map, not the images, placed the points.
TEST(ObstacleDetector, GivenDepthMapReplacesBlockMatching) {
  const StereoRig rig = testing::MastRig();
  const Rigid3d T_site_body = RoverPose();
  const Eigen::Vector3d ahead = T_site_body * Eigen::Vector3d(3.0, 0.0, 0.0);
  const SyntheticBox box{ahead.head<2>(), Eigen::Vector2d(0.4, 0.4), 0.2};
  cv::Mat left, right;
  testing::RenderBoxPair(rig, T_site_body, {box}, &left, &right);
  const Rigid3d T_site_left = T_site_body * rig.T_body_left;
  const ObstacleDetector detector(rig, DetectorOptions{});
  ASSERT_TRUE(detector.AcceptsDepthMaps());
  const FrameDetections exact = detector.Detect(left, right, T_site_body, testing::BoxDepthMap(rig.left, T_site_left, {box}));
  const ObstacleCandidate* c = Nearest(exact, box.center_xy_m);
  ASSERT_NE(c, nullptr);
  EXPECT_NEAR(c->height_m, box.height_m, 0.013) << "n_points " << c->n_points;
  EXPECT_LT((c->position_site.head<2>() - box.center_xy_m).norm(), 0.3);
  EXPECT_EQ(exact.workload.disparity_ops, 0);  // no block matching
  const FrameDetections ground = detector.Detect(left, right, T_site_body, testing::BoxDepthMap(rig.left, T_site_left, {}));
  for (const ObstacleCandidate& g : ground.candidates) EXPECT_LT(g.height_m, 0.05) << "at " << g.median_depth_m << " m";

  const cv::Mat depth_m = testing::BoxDepthMap(rig.left, T_site_left, {box});
  EXPECT_THROW(detector.Detect(left, right, T_site_body, depth_m(cv::Rect(0, 0, 256, 384)).clone()), InputError);
  cv::Mat depth_64f;
  depth_m.convertTo(depth_64f, CV_64F);
  EXPECT_THROW(detector.Detect(left, right, T_site_body, depth_64f), InputError);
  DetectorOptions sparse;
  sparse.dense.enabled = false;
  const ObstacleDetector corners(rig, sparse);
  EXPECT_FALSE(corners.AcceptsDepthMaps());
  EXPECT_THROW(corners.Detect(left, right, T_site_body, depth_m), InputError);
  StereoRig rotated = rig;  // not row-aligned: the dense path rectifies, so a left-image z map does not apply
  rotated.T_right_left.linear() = Eigen::AngleAxisd(0.6 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const ObstacleDetector unrectified(rotated, DetectorOptions{});
  EXPECT_FALSE(unrectified.AcceptsDepthMaps());
  EXPECT_THROW(unrectified.Detect(left, right, T_site_body, depth_m), InputError);
}

// A narrow box at 9 m gives a cluster of about a dozen points at the 2 px stride, fewer than the
// fixed dense minimum of 20. Beyond dense.min_points_range_m the minimum shrinks as 1 / range^2,
// so the box is found, but only where the segmentation also has a box around it: the same depth
// under images that do not show it (stereo speckle has no image cue) stays dropped.
TEST(ObstacleDetector, FarSmallClusterNeedsFewerPointsInsideASegmentedBox) {
  const StereoRig rig = testing::MastRig();
  const Rigid3d T_site_body = RoverPose();
  const Eigen::Vector3d ahead = T_site_body * Eigen::Vector3d(9.0, 0.0, 0.0);
  const SyntheticBox box{ahead.head<2>(), Eigen::Vector2d(0.12, 0.12), 0.3};
  cv::Mat left, right, left_empty, right_empty;
  testing::RenderBoxPair(rig, T_site_body, {box}, &left, &right);
  testing::RenderBoxPair(rig, T_site_body, {}, &left_empty, &right_empty);
  const Rigid3d T_site_left = T_site_body * rig.T_body_left;
  const cv::Mat depth_m = testing::BoxDepthMap(rig.left, T_site_left, {box});
  auto tall_near_box = [&](const FrameDetections& d) {
    const ObstacleCandidate* c = Nearest(d, box.center_xy_m);
    return c != nullptr && (c->position_site.head<2>() - box.center_xy_m).norm() < 0.4 && c->height_m > 0.15 ? c
                                                                                                            : nullptr;
  };
  DetectorOptions scaled;
  ASSERT_GT(scaled.dense.min_points_range_m, 0);
  const FrameDetections found = ObstacleDetector(rig, scaled).Detect(left, right, T_site_body, depth_m);
  const ObstacleCandidate* c = tall_near_box(found);
  ASSERT_NE(c, nullptr);
  EXPECT_LT(c->n_points, scaled.dense.min_points);
  EXPECT_GE(c->n_points, scaled.dense.min_points_far);
  EXPECT_NEAR(c->height_m, box.height_m, 0.05);

  DetectorOptions fixed;
  fixed.dense.min_points_range_m = 0;
  EXPECT_EQ(tall_near_box(ObstacleDetector(rig, fixed).Detect(left, right, T_site_body, depth_m)), nullptr);
  EXPECT_EQ(tall_near_box(ObstacleDetector(rig, scaled).Detect(left_empty, right_empty, T_site_body, depth_m)),
            nullptr);
}

// A level camera 1 m above the ground: the row 45 px below the horizon (fy 450) sees the ground at
// 10 m, disparity fx B / Z = 450 x 0.12 / 10 = 5.4 px (plus the principal points' offset); 450 px
// below, at 1 m, 54 px. Left columns smaller than that disparity are not seen by the right camera.
TEST(RectifiedGroundPlane, GroundDisparityAndRightVisibilityByHand) {
  RectifiedGroundPlane g;
  g.R_body_rect << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera (right, down, forward) -> body (fwd, left, up)
  g.camera_height_m = 1.0;
  g.fx = g.fy = 450;
  g.cx_left = g.cx_right = 256;
  g.cy = 192;
  g.baseline_m = 0.12;
  EXPECT_NEAR(g.DisparityPx(100, 192 + 45), 5.4, 1e-9);
  EXPECT_NEAR(g.DisparityPx(300, 192 + 450), 54.0, 1e-9);  // the column does not matter for a level camera
  EXPECT_FALSE(g.SeenByRight(5, 192 + 45));
  EXPECT_TRUE(g.SeenByRight(6, 192 + 45));
  EXPECT_FALSE(g.SeenByRight(53, 192 + 450));
  EXPECT_TRUE(g.SeenByRight(55, 192 + 450));
  EXPECT_TRUE(std::isnan(g.DisparityPx(0, 192)));  // the horizon and above: no ground to hide
  EXPECT_TRUE(g.SeenByRight(0, 100));
  g.cx_right = 254;  // principal points 2 px apart: every disparity 2 px larger
  EXPECT_NEAR(g.DisparityPx(100, 192 + 45), 7.4, 1e-9);
  EXPECT_FALSE(g.SeenByRight(7, 192 + 45));
  // Pitched down by 90 degrees (looking straight down from 1 m): every pixel sees ground at 1 m.
  g.cx_right = 256;
  g.R_body_rect << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  EXPECT_NEAR(g.DisparityPx(256, 192), 54.0, 1e-9);
  EXPECT_NEAR(g.DisparityPx(256, 0), 54.0, 1e-9);
}

// 0.45 px of disparity error, camera 0.5 m up, f B = 47.3 px m: the vertical error of a ground point
// is 0.00476 m per metre of range, so the threshold is 5 cm up to 5.3 m and 2 x 0.0571 = 0.114 m at 12 m.
TEST(ObstacleDetector, ElevationThresholdGrowsWithTheGroundsVerticalError) {
  const DetectorOptions o;  // min 0.05 m, 0.45 px, 2 sigmas
  const double fb = 394.2 * 0.12;
  EXPECT_DOUBLE_EQ(ElevationThresholdM(o.clusters, 2.0, 0.5, fb), 0.05);
  EXPECT_DOUBLE_EQ(ElevationThresholdM(o.clusters, 5.0, 0.5, fb), 0.05);
  EXPECT_NEAR(ElevationThresholdM(o.clusters, 12.0, 0.5, fb), 2 * 12.0 * 0.5 * 0.45 / fb, 1e-12);
  EXPECT_NEAR(ElevationThresholdM(o.clusters, 12.0, 0.5, fb), 0.114, 0.001);
  EXPECT_NEAR(ElevationThresholdM(o.clusters, 12.0, 1.0, fb), 0.228, 0.001);  // a higher camera sees the ground steeper
  DetectorOptions fixed = o;
  fixed.clusters.elevation_sigmas = 0;  // the fixed 5 cm
  EXPECT_DOUBLE_EQ(ElevationThresholdM(fixed.clusters, 12.0, 0.5, fb), 0.05);
  EXPECT_DOUBLE_EQ(ElevationThresholdM(o.clusters, 12.0, -0.2, fb), 0.05);  // a camera below the body origin: no growth
  DetectorOptions bad = o;
  bad.clusters.elevation_noise_px = -1;
  EXPECT_FALSE(bad.Validate().empty());
}

TEST(ObstacleDetector, HarmonicMeanIsEq5) {
  EXPECT_DOUBLE_EQ(HarmonicConfidence(1, 1, 1), 1);
  EXPECT_DOUBLE_EQ(HarmonicConfidence(0.5, 1, 1), 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(HarmonicConfidence(0.2, 0.5, 0.8), 3.0 / (5 + 2 + 1.25));
  EXPECT_EQ(HarmonicConfidence(0, 1, 1), 0);
}

TEST(ObstacleDetector, ValidateAndInputErrors) {
  EXPECT_EQ(DetectorOptions{}.Validate(), "");
  auto invalid = [](auto mutate) {
    DetectorOptions o;
    mutate(o);
    return !o.Validate().empty();
  };
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.corners.ratio = 0; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.corners.ratio = 1.5; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.candidates.min_points = 1; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.matching.min_depth_m = 0; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.matching.min_ncc = 2; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.corners.fast_threshold = 0; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.candidates.outlier_sigmas = 0; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.candidates.zero_confidence_depth_m = 1; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.candidates.max_depth_std_m = 0; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.segmentation.final_dilate_px = -1; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.dense.block_px = 8; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.dense.block_px = 3; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.dense.min_points = 1; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.dense.min_points_range_m = -1; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.dense.min_points_far = 1; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.dense.min_points_far = o.dense.min_points + 1; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.dense.stride_px = 0; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.dense.height_quantile = 0.4; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.clusters.cell_m = 0; }));
  EXPECT_TRUE(invalid([](DetectorOptions& o) { o.clusters.link_across_px = -1; }));
  // The error names the step's section as the configuration keys do.
  DetectorOptions far;
  far.dense.min_points_far = 1;
  EXPECT_EQ(far.Validate(), "dense.min_points_far must be in [2, min_points]");
  DetectorOptions clusters;
  clusters.clusters.min_points = 1;
  EXPECT_EQ(clusters.Validate(), "clusters.min_points must be >= candidates.min_points");
  const StereoRig rig = testing::MastRig();
  DetectorOptions bad;
  bad.corners.ratio = 0;
  EXPECT_THROW(ObstacleDetector(rig, bad), InputError);
  StereoRig bad_rig = rig;
  bad_rig.left.fx = 0;
  EXPECT_THROW(ObstacleDetector(bad_rig, DetectorOptions{}), InputError);
  const ObstacleDetector detector(rig, DetectorOptions{});
  const cv::Mat small(100, 100, CV_8UC3, cv::Scalar(0));
  const cv::Mat good(384, 512, CV_8UC3, cv::Scalar(0));
  EXPECT_THROW(detector.Detect(small, good, Rigid3d::Identity()), InputError);
  EXPECT_THROW(detector.Detect(good, cv::Mat(384, 512, CV_32F), Rigid3d::Identity()), InputError);
  EXPECT_TRUE(detector.Detect(good, good, Rigid3d::Identity()).candidates.empty());
}

}  // namespace
}  // namespace rovernav::hazard
