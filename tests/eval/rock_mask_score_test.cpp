// eval rock-masks: the scoring rule on hand-made masks.
#include "eval/rock_mask_score.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace rovernav::eval {
namespace {

TEST(ScoreRockMask, PixelIouRecallAndPrecisionByTheRule) {
  cv::Mat truth = cv::Mat::zeros(80, 100, CV_8U);
  truth(cv::Rect(10, 10, 10, 10)).setTo(255);  // rock A, 100 px
  truth(cv::Rect(40, 10, 8, 8)).setTo(255);    // rock B, 64 px
  truth(cv::Rect(80, 70, 3, 3)).setTo(255);    // 9 px: below min area, not a rock (still truth pixels)
  cv::Mat rois = cv::Mat::zeros(truth.size(), CV_32S);
  rois(cv::Rect(10, 10, 10, 5)).setTo(1);  // rock ROI, all on A: A found
  rois(cv::Rect(60, 40, 10, 10)).setTo(2); // rock ROI on ground
  rois(cv::Rect(40, 10, 8, 8)).setTo(3);   // ground ROI exactly on B: B detected, not found
  const RockMaskScore s = ScoreRockMask(rois, {true, true, false}, truth, 50);
  EXPECT_EQ(s.predicted_px, 150);
  EXPECT_EQ(s.truth_px, 173);
  EXPECT_EQ(s.intersection_px, 50);
  EXPECT_EQ(s.union_px, 273);
  EXPECT_DOUBLE_EQ(s.Iou(), 50.0 / 273.0);
  EXPECT_EQ(s.truth_rocks, 2);
  EXPECT_EQ(s.rocks_found, 1);
  EXPECT_EQ(s.rocks_detected, 2);
  EXPECT_EQ(s.rock_rois, 2);
  EXPECT_EQ(s.rock_rois_on_rock, 1);
  EXPECT_EQ(s.rois, 3);
  // A rock ROI half on A and half off still finds A (half of its pixels inside).
  rois.setTo(0);
  rois(cv::Rect(15, 12, 10, 2)).setTo(1);
  EXPECT_EQ(ScoreRockMask(rois, {true}, truth, 50).rocks_found, 1);
  rois(cv::Rect(14, 12, 1, 2)).setTo(0);  // now 10 of 18 px off A
  rois(cv::Rect(25, 12, 2, 2)).setTo(1);
  EXPECT_EQ(ScoreRockMask(rois, {true}, truth, 50).rocks_found, 0);
}

TEST(ScoreRockOutline, PixelIouAndInstancesByIouOfOneHalf) {
  cv::Mat truth = cv::Mat::zeros(80, 100, CV_8U);
  truth(cv::Rect(10, 10, 10, 10)).setTo(255);  // rock A, 100 px
  truth(cv::Rect(40, 10, 8, 8)).setTo(255);    // rock B, 64 px
  cv::Mat outline = cv::Mat::zeros(truth.size(), CV_8U);
  outline(cv::Rect(10, 10, 10, 8)).setTo(255);  // 80 px inside A: IoU 0.8, A outlined
  outline(cv::Rect(38, 8, 14, 14)).setTo(255);  // 196 px around B: IoU 64 / 196 < 0.5
  outline(cv::Rect(70, 50, 10, 10)).setTo(255); // 100 px on ground
  outline(cv::Rect(90, 70, 3, 3)).setTo(255);   // 9 px: below the size of a counted outline
  RockMaskScore s;
  ScoreRockOutline(outline, truth, 50, &s);
  EXPECT_EQ(s.outline_px, 80 + 196 + 100 + 9);
  EXPECT_EQ(s.outline_intersection_px, 80 + 64);
  EXPECT_EQ(s.outline_union_px, 80 + 196 + 100 + 9 + 20);  // A's 20 px outside the outline
  EXPECT_EQ(s.rocks_outlined, 1);
  EXPECT_EQ(s.outlines, 3);
  EXPECT_EQ(s.outlines_correct, 1);
  // One outline over both rocks (and the ground between): neither is outlined on its own.
  outline.setTo(0);
  outline(cv::Rect(10, 10, 38, 10)).setTo(255);
  RockMaskScore merged;
  ScoreRockOutline(outline, truth, 50, &merged);
  EXPECT_EQ(merged.rocks_outlined, 0);
  EXPECT_EQ(merged.outlines_correct, 0);
}

TEST(RockPixelsOfMask, YellowIsRock) {
  cv::Mat mask(2, 3, CV_8UC3, cv::Scalar(0, 0, 0));
  mask.at<cv::Vec3b>(0, 0) = {0, 255, 255};    // yellow (BGR)
  mask.at<cv::Vec3b>(0, 1) = {255, 255, 255};  // white
  mask.at<cv::Vec3b>(1, 2) = {20, 230, 240};   // yellow after JPEG-ish noise
  const cv::Mat rock = RockPixelsOfMask(mask);
  EXPECT_EQ(rock.at<std::uint8_t>(0, 0), 255);
  EXPECT_EQ(rock.at<std::uint8_t>(0, 1), 0);
  EXPECT_EQ(rock.at<std::uint8_t>(1, 2), 255);
  EXPECT_EQ(cv::countNonZero(rock), 2);
}

}  // namespace
}  // namespace rovernav::eval
