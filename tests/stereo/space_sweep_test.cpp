// Space sweep on synthetic pairs rendered through exact plane homographies (common/synthetic_stereo.h).
#include "stereo/space_sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <thread>
#include <opencv2/imgproc.hpp>

#include "common/synthetic_stereo.h"
#include "core/error.h"
#include "stereo/ground_fit.h"
#include "stereo/sub_plane.h"
#include "stereo/sweep_kernel.h"

namespace rovernav::stereo {
namespace {

using testing::CompareDepth;
using testing::TexturedPlane;

struct Pair {
  StereoRig rig;
  cv::Mat left, right, depth;  // depth: truth in the left camera
};

// A textured fronto-parallel plane at depth_m filling both views.
Pair FrontoScene(double depth_m, double yaw_deg) {
  Pair pair;
  pair.rig = testing::SmallRig(yaw_deg);
  TexturedPlane plane;
  plane.texel_m = 0.004;
  plane.texture = testing::RandomTexture(800, 450, 7);
  plane.e1 = Eigen::Vector3d::UnitX();
  plane.e2 = Eigen::Vector3d::UnitY();
  plane.origin = Eigen::Vector3d(-1.3, -0.9, depth_m);
  pair.left = cv::Mat(180, 240, CV_8U, cv::Scalar(0));
  pair.right = pair.left.clone();
  testing::DrawPlane(plane, pair.rig.left, Rigid3d::Identity(), &pair.left, nullptr);
  testing::DrawPlane(plane, pair.rig.right, pair.rig.T_right_left, &pair.right, nullptr);
  pair.depth = testing::PlaneDepth(plane, pair.rig.left);
  return pair;
}

// Textured ground seen from 0.8 m by a camera pitched down 40 degrees.
constexpr double kHeightM = 0.8, kPitchDeg = 40;
Eigen::Vector3d UpLeft() {
  const double t = kPitchDeg * M_PI / 180;
  return {0, -std::cos(t), -std::sin(t)};
}
Pair GroundScene() {
  Pair pair;
  pair.rig = testing::SmallRig(1.0, 0.12);
  const Eigen::Vector3d up = UpLeft();
  TexturedPlane ground;
  ground.texel_m = 0.004;
  ground.texture = testing::RandomTexture(750, 750, 11);
  ground.e1 = Eigen::Vector3d::UnitX();
  ground.e2 = up.cross(ground.e1).normalized();  // forward along the ground
  ground.origin = -kHeightM * up - 1.5 * ground.e1;
  pair.left = cv::Mat(180, 240, CV_8U, cv::Scalar(0));
  pair.right = pair.left.clone();
  testing::DrawPlane(ground, pair.rig.left, Rigid3d::Identity(), &pair.left, nullptr);
  testing::DrawPlane(ground, pair.rig.right, pair.rig.T_right_left, &pair.right, nullptr);
  pair.depth = testing::PlaneDepth(ground, pair.rig.left);
  return pair;
}

// Ground-parallel planes on the scene's ground, 5 cm either side.
SweepOptions GroundSweep() {
  SweepOptions o;
  o.family = PlaneFamily::kGroundParallel;
  o.ground.up_left = UpLeft();
  o.ground.camera_height_m = kHeightM;
  o.min_height_m = -0.05, o.max_height_m = 0.05, o.num_planes = 24;
  return o;
}

// Pixels away from the image border and the band the right camera cannot see.
cv::Mat InteriorMask(int band_px) {
  cv::Mat mask(180, 240, CV_8U, cv::Scalar(0));
  mask(cv::Rect(band_px, 6, 240 - band_px - 6, 168)).setTo(255);
  return mask;
}

TEST(SpaceSweep, RecoversFrontoParallelPlaneToSubCentimetre) {
  const Pair pair = FrontoScene(2.037, 1.5);
  SweepOptions o;
  o.min_depth_m = 1.5, o.max_depth_m = 3.0, o.num_planes = 40;
  const DepthResult result = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  EXPECT_FALSE(result.workload.rectified_fast_path);  // yawed right camera: real warps
  EXPECT_EQ(result.workload.pixel_planes, 2 * 240LL * 180 * 40);  // left and right reference sweeps
  const auto error = CompareDepth(result.depth_m, pair.depth, InteriorMask(70));
  EXPECT_GT(error.valid, 0.95 * error.considered);
  EXPECT_LT(error.mean_abs_m, 0.01) << "valid " << error.valid << " of " << error.considered;
}

TEST(SpaceSweep, PlainWinnerTakeAllAndSadAlsoRecoverThePlane) {
  const Pair pair = FrontoScene(2.31, 0.0);
  for (const CostKind cost : {CostKind::kZncc, CostKind::kSad}) {
    SweepOptions o;
    o.min_depth_m = 1.5, o.max_depth_m = 3.0, o.num_planes = 40;
    o.aggregate = false;
    o.cost = cost;
    o.window_size = 7;
    const DepthResult result = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
    const auto error = CompareDepth(result.depth_m, pair.depth, InteriorMask(70));
    EXPECT_GT(error.valid, 0.9 * error.considered);
    EXPECT_LT(error.mean_abs_m, 0.02) << (cost == CostKind::kSad ? "SAD" : "ZNCC");
  }
}

TEST(SpaceSweep, RectifiedPairAtWholeDisparitiesTakesTheShiftPath) {
  const Pair pair = FrontoScene(2.1, 0.0);
  // Planes at disparities 30..61 px: Z = f B / d.
  SweepOptions o;
  o.num_planes = 32;
  o.min_depth_m = 400 * 0.25 / 61, o.max_depth_m = 400 * 0.25 / 30;
  const DepthResult result = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  EXPECT_TRUE(result.workload.rectified_fast_path);
  const auto error = CompareDepth(result.depth_m, pair.depth, InteriorMask(70));
  EXPECT_GT(error.valid, 0.95 * error.considered);
  EXPECT_LT(error.mean_abs_m, 0.01);
}

TEST(SpaceSweep, RecoversTiltedGroundPlaneToSubCentimetre) {
  const Pair pair = GroundScene();
  SweepOptions o = GroundSweep();
  const DepthResult result = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  const auto error = CompareDepth(result.depth_m, pair.depth, InteriorMask(56));
  EXPECT_GT(error.valid, 0.95 * error.considered);
  EXPECT_LT(error.mean_abs_m, 0.01);
  EXPECT_NEAR(result.plane_normal_left.dot(UpLeft()), -1.0, 1e-12);
}

TEST(SpaceSweep, GroundAlignedSweepBeatsFrontoParallelOnGround) {
  const Pair pair = GroundScene();
  const cv::Mat mask = InteriorMask(56);
  for (const bool aggregate : {false, true}) {
    SweepOptions fronto;
    fronto.min_depth_m = 0.8, fronto.max_depth_m = 2.2, fronto.num_planes = 48;
    fronto.aggregate = aggregate;
    fronto.window_size = 9;  // a larger window suffers more from the slant
    SweepOptions ground = fronto;
    ground.family = PlaneFamily::kGroundParallel;
    ground.ground.up_left = UpLeft();
    ground.ground.camera_height_m = kHeightM;
    ground.min_height_m = -0.05, ground.max_height_m = 0.05, ground.num_planes = 24;
    const auto e_fronto = CompareDepth(SpaceSweep(fronto).Run(pair.left, pair.right, pair.rig).depth_m, pair.depth, mask);
    const auto e_ground = CompareDepth(SpaceSweep(ground).Run(pair.left, pair.right, pair.rig).depth_m, pair.depth, mask);
    EXPECT_LT(e_ground.mean_abs_m, e_fronto.mean_abs_m) << "aggregate " << aggregate;
    EXPECT_GE(e_ground.valid, e_fronto.valid * 0.98) << "aggregate " << aggregate;
  }
}

TEST(SpaceSweep, MarksTexturelessAndOccludedPixelsInvalid) {
  Pair pair;
  pair.rig = testing::SmallRig(0.0, 0.12);
  TexturedPlane back;
  back.texture = testing::RandomTexture(500, 400, 3);
  back.texel_m = 0.008;
  back.e1 = Eigen::Vector3d::UnitX(), back.e2 = Eigen::Vector3d::UnitY();
  back.origin = Eigen::Vector3d(-2.0, -1.6, 3.0);
  // A flat patch: image x 150..220, y 8..50 at 3 m.
  const auto texel = [&](double x_px, double y_px) {
    return cv::Point(static_cast<int>(((x_px - 119.5) * 3 / 400 + 2.0) / back.texel_m),
                     static_cast<int>(((y_px - 89.5) * 3 / 400 + 1.6) / back.texel_m));
  };
  cv::rectangle(back.texture, texel(150, 8), texel(220, 50), cv::Scalar(128), cv::FILLED);
  TexturedPlane front;
  front.texture = testing::RandomTexture(150, 150, 5);
  front.texel_m = 0.002;
  front.e1 = back.e1, front.e2 = back.e2;
  front.origin = Eigen::Vector3d(-0.05, -0.1, 1.2);  // x -0.05..0.25 m at 1.2 m
  pair.left = cv::Mat(180, 240, CV_8U, cv::Scalar(0));
  pair.right = pair.left.clone();
  cv::Mat front_left, front_right;
  for (const auto& [image, T, fmask] : {std::tuple{&pair.left, Rigid3d::Identity(), &front_left},
                                        std::tuple{&pair.right, pair.rig.T_right_left, &front_right}}) {
    testing::DrawPlane(back, pair.rig.left, T, image, nullptr);
    testing::DrawPlane(front, pair.rig.left, T, image, fmask);
  }

  // Plain, then with the map stage's post-passes (refinement, speckle removal): both must still
  // mark the occluded strip and the flat patch invalid.
  for (const bool post : {false, true}) {
  SCOPED_TRACE(post ? "refined, speckles removed" : "plain");
  SweepOptions o;
  o.min_depth_m = 1.0, o.max_depth_m = 4.0, o.num_planes = 40;
  if (post) o.refine_step_px = 0.5, o.speckle_max_px = 50;
  const DepthResult result = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);

  int flat = 0, flat_nan = 0, occluded = 0, occluded_nan = 0, visible = 0, visible_valid = 0;
  for (int y = 8; y < 172; ++y) {
    for (int x = 50; x < 232; ++x) {
      const bool is_nan = std::isnan(result.depth_m.at<float>(y, x));
      if (x >= 154 && x <= 216 && y >= 12 && y <= 46) {
        ++flat;
        flat_nan += is_nan;
        continue;
      }
      if (front_left.at<std::uint8_t>(y, x)) continue;
      // Background point seen from the right camera: hidden when the front plane covers it there.
      const int u = static_cast<int>(std::lround(x - 400 * 0.12 / 3.0));
      const bool hidden = u >= 0 && front_right.at<std::uint8_t>(y, u);
      const bool near_hidden = u >= 0 && (front_right.at<std::uint8_t>(y, std::max(0, u - 3)) ||
                                          front_right.at<std::uint8_t>(y, std::min(239, u + 3)));
      const bool near_edge = x >= 150 - 6 && x <= 220 + 6 && y >= 8 - 6 && y <= 50 + 6;
      if (hidden) {
        ++occluded;
        occluded_nan += is_nan;
      } else if (!near_hidden && !near_edge) {
        ++visible;
        visible_valid += !is_nan;
      }
    }
  }
  ASSERT_GT(flat, 1000);
  ASSERT_GT(occluded, 500);
  EXPECT_GT(flat_nan, 0.99 * flat);
  EXPECT_GT(occluded_nan, 0.8 * occluded) << occluded_nan << " of " << occluded;
  EXPECT_GT(visible_valid, 0.85 * visible);  // the left-right check costs a few good pixels
  EXPECT_GT(result.invalid_texture, 0);
  EXPECT_GT(result.invalid_occluded + result.invalid_unique, 0);
  }
}

// Coarse planes (about 3 px of disparity per step at 2 m): the parabola through three aggregated
// costs is off by a good part of a step; the raw-ZNCC refinement must recover the plane much better.
TEST(SpaceSweep, SubPlaneRefinementBeatsTheAggregatedParabolaOnCoarsePlanes) {
  const Pair pair = FrontoScene(2.0, 1.5);
  SweepOptions o;
  o.min_depth_m = 1.0, o.max_depth_m = 4.0, o.num_planes = 24;
  const cv::Mat mask = InteriorMask(80);
  const DepthResult coarse = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  o.refine_step_px = 0.5;
  const DepthResult refined = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  const auto e_coarse = CompareDepth(coarse.depth_m, pair.depth, mask);
  const auto e_refined = CompareDepth(refined.depth_m, pair.depth, mask);
  EXPECT_GT(e_refined.valid, 0.9 * e_refined.considered);
  EXPECT_LT(e_refined.mean_abs_m, 0.5 * e_coarse.mean_abs_m) << "parabola " << e_coarse.mean_abs_m;
  EXPECT_LT(e_refined.mean_abs_m, 0.005);  // 2 m at 100 px disparity: 0.1 px is 2 mm
  EXPECT_EQ(refined.workload.pixel_planes, coarse.workload.pixel_planes);  // a post-pass, not more planes
}

bool SameBits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

// Planes at disparities 30..61 px on the rectified fronto scene (the shift path), left sweep only.
SweepOptions RectifiedSweep(int paths) {
  SweepOptions o;
  o.num_planes = 32;
  o.min_depth_m = 400 * 0.25 / 61, o.max_depth_m = 400 * 0.25 / 30;
  o.left_right_check = false, o.occlusion_check = false;
  o.aggregation_paths = paths;
  return o;
}

cv::Mat FlippedUpDown(const cv::Mat& image) {
  cv::Mat flipped;
  cv::flip(image, flipped, 0);
  return flipped;
}

// The eight paths are symmetric under a vertical flip (up-left and down-left trade places, and so
// on) and their sums are exact integers: the winners of the flipped pair are the flipped winners,
// bit for bit. The five top-down paths are not, so the test can tell the two apart.
TEST(SpaceSweep, EightPathsCommuteWithAVerticalFlip) {
  Pair pair = FrontoScene(2.1, 0.0);
  // A nearer textured square: depth edges, where the paths disagree most.
  TexturedPlane box;
  box.texel_m = 0.004;
  box.texture = testing::RandomTexture(100, 100, 3);
  box.e1 = Eigen::Vector3d::UnitX(), box.e2 = Eigen::Vector3d::UnitY();
  box.origin = Eigen::Vector3d(-0.2, -0.25, 1.75);
  testing::DrawPlane(box, pair.rig.left, Rigid3d::Identity(), &pair.left, nullptr);
  testing::DrawPlane(box, pair.rig.right, pair.rig.T_right_left, &pair.right, nullptr);
  for (const int paths : {8, 5}) {
    const SpaceSweep sweep(RectifiedSweep(paths));
    const DepthResult upright = sweep.Run(pair.left, pair.right, pair.rig);
    const DepthResult flipped = sweep.Run(FlippedUpDown(pair.left), FlippedUpDown(pair.right), pair.rig);
    EXPECT_TRUE(upright.workload.rectified_fast_path);
    EXPECT_GT(upright.valid_pixels, 240 * 180 * 3 / 4);
    if (paths == 8) {
      EXPECT_TRUE(SameBits(FlippedUpDown(upright.plane), flipped.plane));
      EXPECT_TRUE(SameBits(FlippedUpDown(upright.confidence), flipped.confidence));
    } else {
      EXPECT_FALSE(SameBits(FlippedUpDown(upright.plane), flipped.plane));
    }
  }
}

// Eight paths recover the plane as five do, and the volume each thread keeps between runs carries
// nothing over: a pair gives the same bits before and after a larger one, and on another thread.
TEST(SpaceSweep, EightPathsRecoverThePlaneAndKeepNothingBetweenRuns) {
  const Pair small = FrontoScene(2.1, 0.0);
  const SpaceSweep sweep(RectifiedSweep(8));
  const DepthResult first = sweep.Run(small.left, small.right, small.rig);
  const auto error = CompareDepth(first.depth_m, small.depth, InteriorMask(70));
  EXPECT_GT(error.valid, 0.95 * error.considered);
  EXPECT_LT(error.mean_abs_m, 0.01);

  Pair large = FrontoScene(2.4, 0.0);
  cv::resize(large.left, large.left, cv::Size(), 2, 2);  // a different size and scene
  cv::resize(large.right, large.right, cv::Size(), 2, 2);
  PinholeIntrinsics twice = large.rig.left;
  twice.width = 480, twice.height = 360, twice.fx = twice.fy = 800, twice.cx = 239.5, twice.cy = 179.5;
  large.rig.left = large.rig.right = twice;
  const DepthResult big = sweep.Run(large.left, large.right, large.rig);
  EXPECT_EQ(big.depth_m.cols, 480);
  const DepthResult again = sweep.Run(small.left, small.right, small.rig);
  EXPECT_TRUE(SameBits(first.plane, again.plane));
  DepthResult elsewhere;
  std::thread([&] { elsewhere = sweep.Run(small.left, small.right, small.rig); }).join();
  EXPECT_TRUE(SameBits(first.plane, elsewhere.plane));
}

// The median removes a few wrong winners inside a surface, keeps a straight depth edge where it
// is, and leaves invalid pixels invalid without letting them pull their neighbours.
TEST(SpaceSweep, MedianFilterRemovesStrayWinnersAndKeepsEdgesAndGaps) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat plane(40, 60, CV_32F, cv::Scalar(10.f));
  plane(cv::Rect(30, 0, 30, 40)).setTo(20.f);  // a vertical edge at x = 30
  plane.at<float>(10, 10) = 25.f;               // a stray winner
  plane(cv::Rect(12, 25, 2, 2)).setTo(3.f);     // a stray 2 x 2 patch
  plane(cv::Rect(40, 15, 3, 3)).setTo(nan);     // a gap on the far side
  const int changed = internal::MedianFilterPlanes(5, 2, &plane);
  EXPECT_EQ(changed, 1 + 4);
  EXPECT_EQ(plane.at<float>(10, 10), 10.f);
  EXPECT_EQ(plane.at<float>(25, 12), 10.f);
  for (int y = 0; y < 40; ++y) {
    EXPECT_EQ(plane.at<float>(y, 29), 10.f) << y;
    EXPECT_EQ(plane.at<float>(y, 30), 20.f) << y;
  }
  EXPECT_TRUE(std::isnan(plane.at<float>(16, 41)));
  EXPECT_EQ(plane.at<float>(16, 39), 20.f);
  EXPECT_EQ(plane.at<float>(14, 41), 20.f);
  int invalid = 0;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 60; ++x) invalid += std::isnan(plane.at<float>(y, x));
  }
  EXPECT_EQ(invalid, 9);  // the gap, nothing more
}

// The two sweeps of the left-right check and the refinement's row stripes run on two threads when
// OpenCV may use two; the output must not depend on it. Every pass is on: ground planes (the
// resampling path), refinement, left-right check, speckles.
TEST(SpaceSweepThreads, SameOutputBitForBitWithOneAndTwoThreads) {
  const Pair pair = GroundScene();
  SweepOptions o = GroundSweep();
  o.min_height_m = -0.1, o.max_height_m = 0.1, o.num_planes = 32;
  o.refine_step_px = 0.5;
  o.speckle_max_px = 20;
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const DepthResult one = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  cv::setNumThreads(2);
  const DepthResult two = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  cv::setNumThreads(threads);
  EXPECT_GT(one.valid_pixels, 180 * 240 / 2);
  EXPECT_TRUE(SameBits(one.depth_m, two.depth_m));
  EXPECT_TRUE(SameBits(one.plane, two.plane));
  EXPECT_TRUE(SameBits(one.confidence, two.confidence));
  EXPECT_EQ(one.valid_pixels, two.valid_pixels);
  EXPECT_EQ(one.invalid_refine, two.invalid_refine);
  EXPECT_EQ(one.invalid_occluded, two.invalid_occluded);
  EXPECT_EQ(one.workload.pixel_planes, two.workload.pixel_planes);
}

// A window larger than the 16-row warp strips takes 32-row strips (the row leaving the window
// must still be in one of the two strips kept).
TEST(SpaceSweep, WindowsWiderThanAWarpStripStillRecoverTheGround) {
  const Pair pair = GroundScene();
  SweepOptions o = GroundSweep();
  o.window_size = 21;
  const DepthResult result = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  const auto error = CompareDepth(result.depth_m, pair.depth, InteriorMask(56));
  EXPECT_GT(error.valid, 0.9 * error.considered);
  EXPECT_LT(error.mean_abs_m, 0.01);
}

// A small blob at a wrong depth inside a large consistent region is removed; the region, and a
// blob larger than the size limit, stay.
TEST(SpaceSweep, SpeckleRemovalDropsSmallRegionsOnly) {
  cv::Mat plane(60, 80, CV_32F, cv::Scalar(10.f));
  cv::Mat reason(60, 80, CV_8U, cv::Scalar(internal::kValid));
  plane(cv::Rect(10, 10, 5, 5)).setTo(20.f);   // 25 px speckle
  plane(cv::Rect(40, 20, 20, 20)).setTo(30.f);  // 400 px region
  for (int x = 0; x < 80; ++x) plane.at<float>(50, x) = 10.f + 0.01f * x;  // a smooth ramp is one region
  const int removed = internal::RemoveSpeckles(100, 1.0, &plane, &reason);
  EXPECT_EQ(removed, 25);
  EXPECT_TRUE(std::isnan(plane.at<float>(12, 12)));
  EXPECT_EQ(reason.at<std::uint8_t>(12, 12), internal::kNotUnique);
  EXPECT_FLOAT_EQ(plane.at<float>(30, 50), 30.f);
  EXPECT_FLOAT_EQ(plane.at<float>(0, 0), 10.f);
  EXPECT_NEAR(plane.at<float>(50, 79), 10.79f, 1e-5);
  EXPECT_EQ(reason.at<std::uint8_t>(0, 0), internal::kValid);
}

// Holes take their neighbours' winner: the median inside a region, the lower side (the
// background) where the right camera could not see; holes that span two surfaces too far apart,
// lie too far from valid pixels, or that `fillable` excludes stay invalid.
TEST(SpaceSweep, HoleFillingTakesTheMedianOrTheBackgroundAndLeavesWhatItCannotTell) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat plane(60, 120, CV_32F, cv::Scalar(10.f));
  plane(cv::Rect(60, 0, 30, 60)).setTo(13.f);  // a step of 3 planes at x = 60
  plane(cv::Rect(90, 0, 30, 60)).setTo(30.f);  // a step of 17 planes at x = 90
  cv::Mat reason(plane.size(), CV_8U, cv::Scalar(internal::kValid));
  auto hole = [&](cv::Rect r, internal::Reason why) {
    plane(r).setTo(nan);
    reason(r).setTo(why);
  };
  hole(cv::Rect(20, 20, 6, 6), internal::kNotUnique);  // inside the 10 region
  hole(cv::Rect(57, 30, 6, 6), internal::kOccluded);   // on the 10 | 13 step
  hole(cv::Rect(87, 30, 6, 6), internal::kOccluded);   // on the 13 | 30 step: too far apart
  hole(cv::Rect(20, 45, 6, 6), internal::kNotUnique);  // not fillable (say, sky)
  hole(cv::Rect(2, 2, 14, 14), internal::kNotUnique);  // wider than max_px from most sides
  cv::Mat fillable(plane.size(), CV_8U, cv::Scalar(1));
  fillable(cv::Rect(20, 45, 6, 6)).setTo(0);
  internal::FillParams params;
  params.max_px = 4, params.min_directions = 6, params.max_spread_planes = 4;
  const internal::FillCounts counts = internal::FillHoles(params, fillable, &plane, &reason);

  EXPECT_EQ(plane.at<float>(22, 22), 10.f);
  EXPECT_EQ(reason.at<std::uint8_t>(22, 22), internal::kValid);
  for (int x = 57; x < 63; ++x) EXPECT_EQ(plane.at<float>(32, x), 10.f) << x;  // the background side
  EXPECT_TRUE(std::isnan(plane.at<float>(32, 89)));
  EXPECT_EQ(reason.at<std::uint8_t>(32, 89), internal::kOccluded);
  EXPECT_TRUE(std::isnan(plane.at<float>(47, 22)));
  EXPECT_TRUE(std::isnan(plane.at<float>(9, 9)));  // its centre: 7 px from every valid pixel
  EXPECT_GT(counts.too_spread, 0);
  EXPECT_EQ(counts.filled, cv::countNonZero(reason == internal::kValid) - (60 * 120 - 4 * 36 - 14 * 14));

  // Off: nothing changes.
  cv::Mat untouched = plane.clone();
  params.max_px = 0;
  EXPECT_EQ(internal::FillHoles(params, fillable, &untouched, &reason).filled, 0);
  EXPECT_TRUE(std::isnan(untouched.at<float>(9, 9)));
}

// In the sweep: a textureless patch on the ground has no depth, and hole filling gives it the
// ground's, marked with confidence 0.
TEST(SpaceSweep, HoleFillingGivesATexturelessPatchTheGroundAroundIt) {
  Pair pair = GroundScene();
  const cv::Rect patch(150, 80, 12, 12);
  pair.left(patch).setTo(128);
  SweepOptions o = GroundSweep();
  const DepthResult holes = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  EXPECT_TRUE(std::isnan(holes.depth_m.at<float>(86, 156)));
  EXPECT_EQ(holes.filled_pixels, 0);
  o.fill_max_px = 32;
  const DepthResult filled = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  const float z = filled.depth_m.at<float>(86, 156), z_truth = pair.depth.at<float>(86, 156);
  EXPECT_NEAR(z, z_truth, 0.01);
  EXPECT_EQ(filled.confidence.at<float>(86, 156), 0.f);
  EXPECT_GE(filled.filled_pixels, 8 * 8);
  EXPECT_EQ(filled.valid_pixels, holes.valid_pixels);  // measured ones; the filled are counted apart
}

// A wide aggregation window with the refinement on a narrow one recovers the ground as the
// narrow window alone does.
TEST(SpaceSweep, ARefinementWindowOfItsOwnKeepsTheGroundAccurate) {
  const Pair pair = GroundScene();
  SweepOptions o = GroundSweep();
  o.window_size = 17, o.refine_window_size = 5, o.refine_step_px = 0.5;
  const DepthResult result = SpaceSweep(o).Run(pair.left, pair.right, pair.rig);
  const auto error = CompareDepth(result.depth_m, pair.depth, InteriorMask(56));
  EXPECT_GT(error.valid, 0.9 * error.considered);
  EXPECT_LT(error.mean_abs_m, 0.005);
}

// The coarse sweep's dominant plane is the ground in view, whatever the attitude said (within
// the tilt bound); beyond the bound there is no fit.
TEST(GroundFit, RecoversTheGroundInViewFromATiltedAttitude) {
  const Pair pair = GroundScene();
  GroundPlane attitude;
  const Eigen::AngleAxisd tilt(15 * M_PI / 180, Eigen::Vector3d::UnitX());
  attitude.up_left = tilt * UpLeft();
  attitude.camera_height_m = 1.2;
  GroundFitOptions options;
  options.pyramid_level = 1;
  options.max_range_m = 3.0;
  const std::optional<GroundFit> fit = FitGroundPlane(pair.left, pair.right, pair.rig, attitude, options);
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT(std::acos(std::min(1.0, fit->plane.up_left.dot(UpLeft()))) * 180 / M_PI, 1.5);
  EXPECT_NEAR(fit->plane.camera_height_m, kHeightM, 0.02);
  EXPECT_NEAR(fit->tilt_deg, 15, 1.5);
  EXPECT_GT(fit->inliers, fit->points / 2);
  EXPECT_LT(fit->high_height_m - fit->low_height_m, 0.05);  // all of the view is that plane

  options.max_tilt_deg = 5;
  EXPECT_FALSE(FitGroundPlane(pair.left, pair.right, pair.rig, attitude, options).has_value());
  options.iterations = 0;
  EXPECT_THROW(FitGroundPlane(pair.left, pair.right, pair.rig, attitude, options), std::invalid_argument);
}

TEST(SpaceSweep, HandlesLensDistortionAndPyramidLevels) {
  Pair pair = FrontoScene(2.2, 1.0);
  // Distort both images with k1 = -0.08: each distorted pixel samples the pinhole image.
  StereoRig rig = pair.rig;
  rig.left.distortion = rig.right.distortion = {-0.08, 0.01, 0, 0, 0};
  const PinholeCamera camera(rig.left);
  cv::Mat map_x(180, 240, CV_32F), map_y(180, 240, CV_32F);
  for (int y = 0; y < 180; ++y) {
    for (int x = 0; x < 240; ++x) {
      const Eigen::Vector2d n((x - rig.left.cx) / rig.left.fx, (y - rig.left.cy) / rig.left.fy);
      const Eigen::Vector2d u = camera.Undistort(n);
      map_x.at<float>(y, x) = static_cast<float>(u.x() * rig.left.fx + rig.left.cx);
      map_y.at<float>(y, x) = static_cast<float>(u.y() * rig.left.fy + rig.left.cy);
    }
  }
  cv::Mat left, right;
  cv::remap(pair.left, left, map_x, map_y, cv::INTER_LINEAR);
  cv::remap(pair.right, right, map_x, map_y, cv::INTER_LINEAR);
  SweepOptions o;
  o.min_depth_m = 1.5, o.max_depth_m = 3.0, o.num_planes = 40;
  const DepthResult full = SpaceSweep(o).Run(left, right, rig);
  cv::Mat mask = InteriorMask(70);
  mask(cv::Rect(0, 0, 240, 20)).setTo(0), mask(cv::Rect(0, 160, 240, 20)).setTo(0);
  mask(cv::Rect(215, 0, 25, 180)).setTo(0);  // corners the distorted frame does not reach
  const auto e_full = CompareDepth(full.depth_m, pair.depth, mask);
  EXPECT_GT(e_full.valid, 0.9 * e_full.considered);
  EXPECT_LT(e_full.mean_abs_m, 0.01);

  o.pyramid_level = 1, o.num_planes = 20;
  const DepthResult half = SpaceSweep(o).Run(left, right, rig);
  ASSERT_EQ(half.depth_m.size(), cv::Size(120, 90));
  EXPECT_DOUBLE_EQ(half.camera.fx, 200.0);
  cv::Mat truth_half, mask_half;
  cv::resize(pair.depth, truth_half, cv::Size(120, 90), 0, 0, cv::INTER_NEAREST);
  cv::resize(mask, mask_half, cv::Size(120, 90), 0, 0, cv::INTER_NEAREST);
  const auto e_half = CompareDepth(half.depth_m, truth_half, mask_half);
  EXPECT_GT(e_half.valid, 0.85 * e_half.considered);
  EXPECT_LT(e_half.mean_abs_m, 0.03);
  EXPECT_EQ(half.workload.pixel_planes, 2 * 120LL * 90 * 20);
  EXPECT_EQ(half.workload.pyramid_level, 1);
}

TEST(SpaceSweep, ValidatesOptionsAndInputs) {
  SweepOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.window_size = 4;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.min_depth_m = 5, o.max_depth_m = 2;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.p2 = 9000;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.refine_step_px = 0.01;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.speckle_max_px = -1;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.left_right_max_planes = 0;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.occlusion_max_planes = -1;
  EXPECT_EQ(o.Validate(), "occlusion_max_planes must be >= 0");
  o = {};
  o.refine_window_size = 4;
  EXPECT_EQ(o.Validate(), "refine_window_size must be 0 (window_size) or odd, 1..31");
  o = {};
  o.fill_max_px = -1;
  EXPECT_EQ(o.Validate(), "fill_max_px must be in [0, 10000]");
  o = {};
  o.fill_min_directions = 9;
  EXPECT_EQ(o.Validate(), "fill_min_directions must be in [1, 8]");
  o = {};
  o.fill_max_spread_planes = -0.5;
  EXPECT_EQ(o.Validate(), "fill_max_spread_planes must be >= 0");
  o = {};
  o.aggregation_paths = 6;
  EXPECT_EQ(o.Validate(), "aggregation_paths must be 5 or 8");
  o = {};
  o.p2 = 3500;  // five paths of 1024 + 3500 fit 16 bits, eight do not
  EXPECT_EQ(o.Validate(), "");
  o.aggregation_paths = 8;
  EXPECT_EQ(o.Validate(), "max_cost + p2 must not exceed 4095");
  o = {};
  o.median_px = 4;
  EXPECT_EQ(o.Validate(), "median_px must be 0, 3 or 5");
  o = {};
  o.median_passes = 0;
  EXPECT_EQ(o.Validate(), "median_passes must be in [1, 10]");
  o = {};
  o.family = PlaneFamily::kGroundParallel;
  o.ground.camera_height_m = 0.3, o.max_height_m = 0.5;
  EXPECT_NE(o.Validate(), "");
  EXPECT_THROW(SpaceSweep{o}, std::invalid_argument);

  const Pair pair = FrontoScene(2.0, 0.0);
  const SpaceSweep sweep(SweepOptions{});
  EXPECT_THROW(sweep.Run(pair.left(cv::Rect(0, 0, 100, 100)), pair.right, pair.rig), InputError);
  cv::Mat wrong_depth;
  pair.left.convertTo(wrong_depth, CV_16U);
  EXPECT_THROW(sweep.Run(wrong_depth, pair.right, pair.rig), InputError);
}

}  // namespace
}  // namespace rovernav::stereo
