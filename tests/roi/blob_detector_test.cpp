#include "roi/blob_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <initializer_list>
#include <random>

#include "roi/roi_features.h"

namespace rovernav::roi {
namespace {

struct Disc {
  cv::Point centre;
  int radius_px;
  int value;
};

// A float image with seeded Gaussian noise added, as 8 bits.
cv::Mat Noisy8(cv::Mat image32, double noise_dn, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0, static_cast<float>(noise_dn));
  for (int y = 0; y < image32.rows; ++y)
    for (int x = 0; x < image32.cols; ++x) image32.at<float>(y, x) += normal(rng);
  cv::Mat out;
  image32.convertTo(out, CV_8U);
  return out;
}

cv::Mat Scene(const std::vector<Disc>& discs, int size_px, double noise_dn, std::uint64_t seed) {
  cv::Mat image(size_px, size_px, CV_32F, cv::Scalar(120));
  for (const Disc& d : discs) cv::circle(image, d.centre, d.radius_px, cv::Scalar(d.value), cv::FILLED, cv::LINE_AA);
  return Noisy8(image, noise_dn, seed);
}

TEST(TwoSigmaFilter, RemovesIsolatedSpeckleKeepsEdges) {
  cv::Mat image(40, 40, CV_32F, cv::Scalar(100));
  image(cv::Rect(20, 0, 20, 40)).setTo(200);  // a step edge
  image.at<float>(10, 10) = 250;              // one speckle
  const cv::Mat f = TwoSigmaFilter(image, 3, 4);
  EXPECT_NEAR(f.at<float>(10, 10), 100, 1e-3);  // speckle outside 2 sigma: neighbours' mean ... or mu
  EXPECT_NEAR(f.at<float>(20, 18), 100, 1e-3);  // both sides of the edge kept
  EXPECT_NEAR(f.at<float>(20, 21), 200, 1e-3);
}

TEST(LocalEntropy, FlatIsZeroTwoLevelsIsOneBit) {
  cv::Mat flat(20, 20, CV_8U, cv::Scalar(7));
  EXPECT_NEAR(LocalEntropy(flat, 5, 256).at<float>(10, 10), 0.0, 1e-6);
  cv::Mat checker(20, 20, CV_8U);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) checker.at<std::uint8_t>(y, x) = ((x + y) % 2) ? 200 : 10;
  // 5 x 5 window: 13 of one level, 12 of the other.
  const double p = 13.0 / 25, q = 12.0 / 25;
  EXPECT_NEAR(LocalEntropy(checker, 5, 256).at<float>(10, 10), -(p * std::log2(p) + q * std::log2(q)), 1e-5);
}

TEST(FillHoles, FillsARing) {
  cv::Mat ring = cv::Mat::zeros(30, 30, CV_8U);
  cv::circle(ring, {15, 15}, 8, cv::Scalar(255), 2);
  EXPECT_EQ(ring.at<std::uint8_t>(15, 15), 0);
  const cv::Mat filled = FillHoles(ring);
  EXPECT_EQ(filled.at<std::uint8_t>(15, 15), 255);
  EXPECT_EQ(filled.at<std::uint8_t>(1, 1), 0);
}

TEST(DetectBlobs, FindsSyntheticRocksAndAnOutcrop) {
  // 0.25 m pixels: dark rocks of 0.5-2 m, one bright 12 m salar, on noisy ground.
  const std::vector<Disc> discs = {{{30, 30}, 1, 60},  {{80, 40}, 2, 50},   {{150, 30}, 3, 40},
                                   {{40, 150}, 4, 50}, {{120, 130}, 24, 220}, {{170, 180}, 2, 45}};
  const cv::Mat image = Scene(discs, 200, 2.0, 3);
  BlobDetectorOptions o;
  ASSERT_EQ(o.Validate(), "");
  const BlobDetection d = DetectBlobs(image, o);
  for (const Disc& disc : discs) {
    bool found = false;
    for (const Blob& b : d.blobs) {
      cv::Rect grown(b.box.x - 1, b.box.y - 1, b.box.width + 2, b.box.height + 2);
      found |= grown.contains(disc.centre);
    }
    EXPECT_TRUE(found) << "disc at " << disc.centre << " r " << disc.radius_px;
  }
  // The salar comes out as one filled blob covering most of its disc.
  int salar_area = 0;
  for (const Blob& b : d.blobs)
    if (b.box.contains({120, 130})) salar_area = std::max(salar_area, b.area_px);
  EXPECT_GT(salar_area, 0.7 * CV_PI * 24 * 24);
  // With the paper's mean and standard deviation the discs widen the distribution and little
  // noise passes; the robust default lets more noise blobs through for the classifier to reject.
  BlobDetectorOptions plain = o;
  plain.robust_statistics = false;
  EXPECT_LE(DetectBlobs(image, plain).blobs.size(), discs.size() + 6u) << "too many false blobs on flat ground";
  EXPECT_LT(d.blobs.size(), 400u);
  for (const Blob& b : d.blobs) {
    EXPECT_GE(b.area_px, 4);  // 0.5 m x 0.5 m at 0.25 m/px
    EXPECT_FALSE(b.polygon_px.empty());
  }
}

// Bright 3 px rocks at the given centres on a larger, blurred bright patch, with seeded noise.
cv::Mat SmallRocksOnAPatch(std::initializer_list<cv::Point> rocks) {
  cv::Mat image(160, 160, CV_32F, cv::Scalar(120));
  cv::rectangle(image, cv::Rect(50, 50, 48, 48), cv::Scalar(150), cv::FILLED);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 3.0);
  for (const cv::Point& rock : rocks) cv::circle(image, rock, 1, cv::Scalar(240), cv::FILLED);
  return Noisy8(image, 1.5, 5);
}

// A small bright rock on a larger bright patch: the patch's coarse-scale blob swallows the rock;
// with the split, the rock is a blob of its own (its fine-scale core), and the blobs still
// partition the label image (blobs[i] labelled i + 1, areas as counted there).
TEST(DetectBlobs, SplitsLargeBlobsIntoFineScaleCores) {
  const cv::Point rock(80, 66);
  const cv::Mat image8 = SmallRocksOnAPatch({rock});
  auto smallest_holding_rock = [&](const BlobDetection& d) {
    int area = 0;
    for (const Blob& b : d.blobs)
      if (b.box.contains(rock) && (area == 0 || b.area_px < area)) area = b.area_px;
    return area;
  };
  BlobDetectorOptions o;
  const BlobDetection whole = DetectBlobs(image8, o);
  ASSERT_GT(smallest_holding_rock(whole), 400) << "the patch is one blob holding the rock";
  o.split_blob_side_m = 1.25;  // 5 x 5 px at 0.25 m/px
  ASSERT_EQ(o.Validate(), "");
  const BlobDetection split = DetectBlobs(image8, o);
  const int rock_area = smallest_holding_rock(split);
  EXPECT_GT(rock_area, 0);
  EXPECT_LE(rock_area, 25);
  for (std::size_t i = 0; i < split.blobs.size(); ++i) {
    EXPECT_EQ(split.blobs[i].label, static_cast<int>(i) + 1);
    EXPECT_EQ(cv::countNonZero(split.labels == split.blobs[i].label), split.blobs[i].area_px) << i;
  }
  EXPECT_EQ(cv::countNonZero(split.mask), cv::countNonZero(split.labels > 0));
  o.split_blob_side_m = -1;
  EXPECT_NE(o.Validate(), "");
  o.split_blob_side_m = 1.25;
  o.split_core_max_sigma_px = 0;
  EXPECT_NE(o.Validate(), "");
  o.split_core_max_sigma_px = 0.5;  // below every Hessian scale: no core to split into
  EXPECT_NE(o.Validate(), "");
}

// Two small rocks a pixel apart inside a larger patch: the cores of the scales up to 2 px merge
// them, those of the 1 px scale alone keep them apart (split_core_max_sigma_px 1).
TEST(DetectBlobs, FinestCoresKeepAdjacentSmallRocksApart) {
  const cv::Point left(80, 66), right(84, 66);
  const cv::Mat image8 = SmallRocksOnAPatch({left, right});
  auto smallest_holding = [](const BlobDetection& d, cv::Point p) {
    const Blob* best = nullptr;
    for (const Blob& b : d.blobs)
      if (b.box.contains(p) && (!best || b.area_px < best->area_px)) best = &b;
    return best ? best->label : 0;
  };
  BlobDetectorOptions o;
  o.split_blob_side_m = 1.25;
  const BlobDetection coarse = DetectBlobs(image8, o);
  ASSERT_NE(smallest_holding(coarse, left), 0);
  EXPECT_EQ(smallest_holding(coarse, left), smallest_holding(coarse, right)) << "one core holds both rocks";
  o.split_core_max_sigma_px = 1.0;
  ASSERT_EQ(o.Validate(), "");
  const BlobDetection fine = DetectBlobs(image8, o);
  const int l = smallest_holding(fine, left), r = smallest_holding(fine, right);
  EXPECT_NE(l, 0);
  EXPECT_NE(r, 0);
  EXPECT_NE(l, r) << "each rock its own core";
}

TEST(DetectBlobs, OptionsValidate) {
  BlobDetectorOptions o;
  o.entropy_window_px = 4;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.hessian_sigmas_px.clear();
  EXPECT_NE(o.Validate(), "");
}

// Rocks whose blobs hold their shadows (the rock disc swept one radius away from a sun in the
// south-east): the measured shift, one radius's worth of the swept centroid per diameter, moves
// every blob centroid back onto its rock; a blob over no rock and a blob over a small part of a
// large rock are not measured.
TEST(ShadowShift, MeasuredOnLabelledRocksAndUndoneByTheCorrection) {
  const cv::Point2d sun = SunDirectionPx(135.0);  // (col, row) towards the sun: south-east
  cv::Mat blobs_mask(200, 200, CV_8U, cv::Scalar(0)), truth(200, 200, CV_8U, cv::Scalar(0));
  const std::vector<std::pair<cv::Point, int>> rocks = {{{40, 40}, 5}, {{120, 50}, 8}, {{60, 140}, 6}, {{150, 150}, 10}};
  for (const auto& [c, r] : rocks) {
    cv::circle(truth, c, r, cv::Scalar(1), cv::FILLED);
    const cv::Point shadow_end(static_cast<int>(std::lround(c.x - r * sun.x)), static_cast<int>(std::lround(c.y - r * sun.y)));
    cv::line(blobs_mask, c, shadow_end, cv::Scalar(255), 2 * r + 1);
    cv::circle(blobs_mask, c, r, cv::Scalar(255), cv::FILLED);
  }
  cv::rectangle(blobs_mask, cv::Rect(170, 10, 12, 12), cv::Scalar(255), cv::FILLED);  // ground
  cv::circle(truth, {20, 180}, 15, cv::Scalar(1), cv::FILLED);                       // a large rock ...
  cv::rectangle(blobs_mask, cv::Rect(14, 174, 5, 5), cv::Scalar(255), cv::FILLED);    // ... barely seen
  BlobDetection detection;
  detection.blobs = ConnectedBlobs(blobs_mask, 1, 0, &detection.labels);
  ASSERT_EQ(detection.blobs.size(), rocks.size() + 2);
  const ShadowShift shift = MeasureShadowShift(truth, detection, sun);
  EXPECT_EQ(shift.rocks, static_cast<int>(rocks.size()));
  EXPECT_GT(shift.along_per_diameter, 0.1);
  EXPECT_LT(shift.along_per_diameter, 0.5);
  EXPECT_NEAR(shift.across_per_diameter, 0.0, 0.02);
  for (const auto& [c, r] : rocks) {
    const Blob& blob = *std::find_if(detection.blobs.begin(), detection.blobs.end(),
                                     [&c = c](const Blob& b) { return b.box.contains(c); });
    EXPECT_GT(cv::norm(blob.centroid_px - cv::Point2d(c)), 0.1 * r);  // the shadow pulls the centroid
    EXPECT_LT(cv::norm(ShadowCorrectedCentroid(blob, sun, shift.along_per_diameter) - cv::Point2d(c)), 0.1 * r + 0.5)
        << "rock at " << c;
  }
}

TEST(RoiFeatures, BlockSizesAndNames) {
  const cv::Mat image = Scene({{{20, 20}, 4, 40}}, 40, 1.0, 1);
  const BlobDetection d = DetectBlobs(image, BlobDetectorOptions{});
  const FeatureImage fi = MakeFeatureImage(image, d.entropy);
  const RoiFeatures f = ExtractFeatures(fi, cv::Rect(16, 16, 9, 9), FeatureOptions{});
  EXPECT_EQ(f.blocks[0].size(), 400u);
  EXPECT_EQ(f.blocks[1].size(), 1200u);
  EXPECT_EQ(f.blocks[2].size(), 1200u);
  EXPECT_EQ(f.blocks[3].size(), 400u);
  EXPECT_EQ(f.blocks[4].size(), 16u * 100u);
  EXPECT_EQ(FeatureSetName(kGrey | kGabor | kEntropy), "grey+entropy+gabor");
  EXPECT_EQ(ParseFeatureSet("hsv+gabor+entropy"), kHsv | kGabor | kEntropy);
  EXPECT_EQ(ParseFeatureSet("hsv+colour"), 0u);
  EXPECT_EQ(Concatenate(f, kGrey | kEntropy, {}).size(), 800u);
}

}  // namespace
}  // namespace rovernav::roi
