// Rock outlines grown from rock ROIs by GrabCut (roi::OutlineRocks, not in 002).
#include "roi/rock_outline.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace rovernav::roi {
namespace {

// Orange, noisy soil with a grey-blue rock disc of radius_px at (150, 150); seeded noise.
cv::Mat SoilWithRock(cv::Mat* rock8, int radius_px = 25) {
  cv::Mat image(300, 300, CV_8UC3, cv::Scalar(60, 110, 170));  // BGR: orange soil
  *rock8 = cv::Mat::zeros(image.size(), CV_8U);
  cv::circle(*rock8, {150, 150}, radius_px, cv::Scalar(255), cv::FILLED);
  image.setTo(cv::Scalar(120, 115, 110), *rock8);  // grey-blue rock
  cv::Mat noise(image.size(), CV_8UC3);
  cv::setRNGSeed(7);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(8));
  cv::Mat noisy;
  cv::add(image, noise, noisy, cv::noArray(), CV_8UC3);
  cv::subtract(noisy, cv::Scalar::all(4), noisy);  // randn into 8 bits keeps only the positive half
  return noisy;
}

double Iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

TEST(OutlineRocks, TwoSmallSeedsGrowToTheWholeRock) {
  // The rover detector's ROIs are texture spots on a rock: two 5 x 5 spots inside the disc.
  cv::Mat rock;
  const cv::Mat image = SoilWithRock(&rock);
  cv::Mat seeds = cv::Mat::zeros(image.size(), CV_8U);
  seeds(cv::Rect(142, 140, 5, 5)).setTo(255);
  seeds(cv::Rect(156, 156, 5, 5)).setTo(255);
  EXPECT_LT(Iou(seeds, rock), 0.05);
  const cv::Mat outline = OutlineRocks(image, seeds, RockOutlineOptions{});
  ASSERT_EQ(outline.type(), CV_8U);
  EXPECT_GT(Iou(outline, rock), 0.85);
  EXPECT_EQ(cv::countNonZero(seeds & ~outline), 0) << "the seeds stay rock";
}

TEST(OutlineRocks, AWindowInsideTheRockIsRetriedWiderThenLeftToTheSeeds) {
  // One 5 x 5 seed at the centre. Its group is the seed grown by merge_px (21 x 21 px), so its first
  // window reaches 31.5 px from the centre: a rock of radius 40 px leaves it only its corners of
  // ground, and it comes out nearly all rock. The window twice as wide holds ground enough.
  cv::Mat rock;
  const cv::Mat image = SoilWithRock(&rock, 40);
  cv::Mat seeds = cv::Mat::zeros(image.size(), CV_8U);
  seeds(cv::Rect(148, 148, 5, 5)).setTo(255);
  EXPECT_GT(Iou(OutlineRocks(image, seeds, RockOutlineOptions{}), rock), 0.85);
  // A rock of radius 90 px holds both windows: the seed alone is kept, not a square of rock.
  const cv::Mat big_image = SoilWithRock(&rock, 90);
  EXPECT_EQ(cv::countNonZero(OutlineRocks(big_image, seeds, RockOutlineOptions{}) != seeds), 0);
}

TEST(OutlineRocks, AFalseRockRoiOnPlainGroundDoesNotGrow) {
  // A rock ROI on the soil (a classifier's false rock): its colour is the ground's, so GrabCut has
  // nothing to grow it into, and it stays as small as it was.
  cv::Mat rock;
  const cv::Mat image = SoilWithRock(&rock);
  cv::Mat seeds = cv::Mat::zeros(image.size(), CV_8U);
  seeds(cv::Rect(40, 240, 5, 5)).setTo(255);
  EXPECT_LE(cv::countNonZero(OutlineRocks(image, seeds, RockOutlineOptions{})), 2 * 25);
}

TEST(OutlineRocks, NoSeedNoOutline) {
  cv::Mat rock;
  const cv::Mat image = SoilWithRock(&rock);
  EXPECT_EQ(cv::countNonZero(OutlineRocks(image, cv::Mat::zeros(image.size(), CV_8U), RockOutlineOptions{})), 0);
}

TEST(OutlineRocks, BadOptionsAreInputErrors) {
  cv::Mat rock;
  const cv::Mat image = SoilWithRock(&rock);
  RockOutlineOptions o;
  o.iterations = 0;
  EXPECT_THROW(OutlineRocks(image, rock, o), InputError);
  o = RockOutlineOptions{};
  o.grow = -1;
  EXPECT_NE(o.Validate().find("grow"), std::string::npos);
  o = RockOutlineOptions{};
  o.max_window_share = 0;
  EXPECT_NE(o.Validate().find("max_window_share"), std::string::npos);
}

}  // namespace
}  // namespace rovernav::roi
