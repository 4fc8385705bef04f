#include "roi/rover_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace rovernav::roi {
namespace {

TEST(FitGroundLine, FindsTheGroundAndWhatStandsAboveIt) {
  // Ground disparity 0.2 * row + 4 (rows 20..119); a 10 x 10 "rock" 8 px closer at rows 80-89.
  cv::Mat d(120, 160, CV_32F, cv::Scalar(std::nanf("")));
  for (int y = 20; y < 120; ++y) d.row(y).setTo(0.2 * y + 4);
  d(cv::Rect(70, 80, 10, 10)) += 8.0f;
  const GroundLine line = FitGroundLine(d, 64, 200, 1);
  ASSERT_TRUE(line.valid);
  EXPECT_NEAR(line.slope, 0.2, 0.02);
  EXPECT_NEAR(line.intercept, 4.5, 1.0);  // modes are bin centres (+0.5)
  const cv::Mat above = AboveGround(d, line, 1.5);
  EXPECT_EQ(cv::countNonZero(above(cv::Rect(70, 80, 10, 10))), 100);
  EXPECT_EQ(cv::countNonZero(above), 100);
}

TEST(GraphSaliency, ASingleBrightSpotIsTheSalientPlace) {
  cv::Mat image(96, 128, CV_8U, cv::Scalar(90));
  cv::circle(image, {40, 60}, 6, cv::Scalar(230), cv::FILLED);
  SaliencyOptions o;
  o.grid_cols = 16;
  ASSERT_EQ(o.Validate(), "");
  const cv::Mat s = GraphSaliency(image, o);
  cv::Point peak;
  cv::minMaxLoc(s, nullptr, nullptr, nullptr, &peak);
  EXPECT_LT(std::hypot(peak.x - 40, peak.y - 60), 12.0);
  EXPECT_GT(cv::countNonZero(SalientMask(image, o)(cv::Rect(30, 50, 20, 20))), 0);
  o.grid_cols = 2;
  EXPECT_NE(o.Validate(), "");
}

TEST(RoverDetectorOptions, Validate) {
  RoverDetectorOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.num_disparities = 40;
  EXPECT_NE(o.Validate(), "");
}

}  // namespace
}  // namespace rovernav::roi
