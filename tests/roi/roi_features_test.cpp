// The blob descriptors (kBlob, not in 002): sun-side asymmetry and the noise they are scaled by.
#include "roi/roi_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "roi/blob_detector.h"

namespace rovernav::roi {
namespace {

// Flat ground of 100 DN with Gaussian noise; rocks as discs lit from sun_dir (col, row): the
// sunlit half brighter, the cast shadow beyond the anti-sun side dark. Noise blobs: symmetric
// dark discs of the same size. Returns the image; rock and blob centres through the pointers.
cv::Mat ShadedScene(cv::Point2d sun_dir, int rocks, int noise_blobs, double noise_dn, std::uint64_t seed,
                    std::vector<cv::Point>* rock_centres, std::vector<cv::Point>* blob_centres) {
  std::mt19937_64 rng(seed);
  cv::Mat img(240, 240, CV_32F, cv::Scalar(100));
  std::uniform_int_distribution<int> pos(15, 224);
  for (int i = 0; i < rocks + noise_blobs; ++i) {
    const cv::Point c(pos(rng), pos(rng));
    const int r = 3;
    if (i < rocks) {
      // Shadow first (offset away from the sun), then the rock: sunlit half 140, other half 90.
      cv::circle(img, cv::Point(static_cast<int>(std::lround(c.x - 2.5 * sun_dir.x)), static_cast<int>(std::lround(c.y - 2.5 * sun_dir.y))),
                 r, cv::Scalar(45), cv::FILLED);
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
          if (dx * dx + dy * dy <= r * r)
            img.at<float>(c.y + dy, c.x + dx) = dx * sun_dir.x + dy * sun_dir.y >= 0 ? 140.0f : 90.0f;
      if (rock_centres) rock_centres->push_back(c);
    } else {
      cv::circle(img, c, r, cv::Scalar(70), cv::FILLED);
      if (blob_centres) blob_centres->push_back(c);
    }
  }
  cv::Mat noise(img.size(), CV_32F);
  cv::randn(noise, 0, noise_dn);
  img += noise;
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

constexpr int kAlongSun = 7;   // index of the moment along the shading direction in BlobDescriptors
constexpr int kOuterStep = 10; // sunlit-side minus anti-sun-side brightness just outside the blob

TEST(BlobDescriptors, RockHasSunSideAsymmetryNoiseBlobHasNot) {
  const cv::Point2d sun = SunDirectionPx(120.0);  // towards east-south-east
  EXPECT_NEAR(sun.x, std::sin(120.0 * CV_PI / 180), 1e-12);
  EXPECT_NEAR(sun.y, -std::cos(120.0 * CV_PI / 180), 1e-12);
  std::vector<cv::Point> rocks, blobs;
  const cv::Mat image = ShadedScene(sun, 1, 1, 1.0, 3, &rocks, &blobs);
  FeatureImage fi = MakeFeatureImage(image, cv::Mat(image.size(), CV_32F, cv::Scalar(0)), cv::Mat());
  fi.shading_dir = sun;
  const FeatureOptions o;
  const std::vector<float> rock = BlobDescriptors(fi, cv::Rect(rocks[0].x - 3, rocks[0].y - 3, 7, 7), 0, o);
  const std::vector<float> blob = BlobDescriptors(fi, cv::Rect(blobs[0].x - 3, blobs[0].y - 3, 7, 7), 0, o);
  ASSERT_EQ(rock.size(), 13u);
  EXPECT_GT(rock[kAlongSun], 1.0f);
  EXPECT_LT(std::abs(blob[kAlongSun]), 0.5f);
  EXPECT_GT(rock[kOuterStep], 1.5f);  // ground on the sun side, shadow on the other
  EXPECT_LT(std::abs(blob[kOuterStep]), 1.0f);
  // Unknown direction: the shading descriptors are zero, the others are still there.
  fi.shading_dir = {0, 0};
  const std::vector<float> unknown = BlobDescriptors(fi, cv::Rect(rocks[0].x - 3, rocks[0].y - 3, 7, 7), 0, o);
  EXPECT_FLOAT_EQ(unknown[kOuterStep], 0.0f);
  EXPECT_FLOAT_EQ(unknown[3], rock[3]);
}

TEST(RoiFeatures, GaborBankEqualsFilteringThenPooling) {
  // 3.2.1: the bank computed only at the pooled positions must equal filter2D (reflected border)
  // followed by INTER_AREA to half size, the way it was first written.
  cv::Mat image(40, 40, CV_8U);
  cv::randu(image, 0, 255);
  FeatureOptions o;
  o.context = 0;
  o.min_context_px = 0;
  const cv::Rect box(10, 12, 20, 20);
  const RoiFeatures f = ExtractFeatures(MakeFeatureImage(image, cv::Mat(image.size(), CV_32F, cv::Scalar(0))), box, o);
  cv::Mat g32;
  image(box).convertTo(g32, CV_32F, 1.0 / 255.0);
  g32 -= cv::mean(g32)[0];
  std::vector<float> expected;
  for (double sigma : o.gabor_sigmas_px) {
    const int k = 2 * static_cast<int>(std::ceil(2.5 * sigma)) + 1;
    for (int t = 0; t < o.gabor_orientations; ++t)
      for (double phase : o.gabor_phases_rad) {
        const cv::Mat kernel = cv::getGaborKernel(cv::Size(k, k), sigma, CV_PI * t / o.gabor_orientations,
                                                  o.gabor_wavelength_per_sigma * sigma, 1.0, phase, CV_32F);
        cv::Mat response, pooled;
        cv::filter2D(g32, response, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
        cv::resize(response, pooled, cv::Size(10, 10), 0, 0, cv::INTER_AREA);
        expected.insert(expected.end(), pooled.ptr<float>(), pooled.ptr<float>() + 100);
      }
  }
  ASSERT_EQ(f.blocks[4].size(), expected.size());
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    worst = std::max(worst, static_cast<double>(std::abs(f.blocks[4][i] - expected[i])));
    scale = std::max(scale, static_cast<double>(std::abs(expected[i])));
  }
  EXPECT_GT(scale, 0.1);
  EXPECT_LT(worst, 1e-4 * scale);
}

TEST(BlobDescriptors, DemReliefUnderTheBlob) {
  // A 20 x 20 DEM of 1 m posts on a 0.1 m / post slope with one 0.4 m bump at post (12, 7); the
  // image at 0.25 m / px over the same corner. The slope is no relief, the bump is.
  cv::Mat dem(20, 20, CV_32F);
  for (int r = 0; r < 20; ++r)
    for (int c = 0; c < 20; ++c) dem.at<float>(r, c) = 100.0f + 0.1f * c;
  dem.at<float>(7, 12) += 0.4f;
  dem.at<float>(0, 0) = -32768.0f;  // no-data post
  const std::array<double, 6> dem_gt{5000, 1.0, 0, 2000, 0, -1.0}, image_gt{5000, 0.25, 0, 2000, 0, -0.25};
  const cv::Mat relief = DemReliefOnImage(dem, dem_gt, image_gt, cv::Size(80, 80));
  ASSERT_EQ(relief.size(), cv::Size(80, 80));
  // The post's centre is at image (49.5, 29.5): pixels 49-50 x 29-30 are 1/8 post from it each
  // way, bilinear weight 0.875^2; one post off (pixel 45) the bump is gone.
  for (int r : {29, 30})
    for (int c : {49, 50}) EXPECT_NEAR(relief.at<float>(r, c), 0.4f * 0.875f * 0.875f, 0.01f) << r << ", " << c;
  EXPECT_LT(relief.at<float>(29, 45), 0.06f);
  EXPECT_NEAR(relief.at<float>(60, 20), 0.0f, 1e-4f);
  EXPECT_NEAR(relief.at<float>(1, 1), 0.0f, 1e-4f);
  // As a descriptor: a blob on the bump against one on the slope.
  cv::Mat image(80, 80, CV_8U, cv::Scalar(100));
  FeatureImage fi = MakeFeatureImage(image, cv::Mat(image.size(), CV_32F, cv::Scalar(0)), cv::Mat());
  fi.relief_m = relief;
  const std::vector<float> on = BlobDescriptors(fi, cv::Rect(48, 28, 3, 3), 0, FeatureOptions{});
  const std::vector<float> off = BlobDescriptors(fi, cv::Rect(20, 60, 3, 3), 0, FeatureOptions{});
  EXPECT_GT(on[11], 2.0f);  // asinh(0.3 / 0.05)
  EXPECT_LT(std::abs(off[11]), 0.01f);
  fi.relief_m = cv::Mat();
  EXPECT_FLOAT_EQ(BlobDescriptors(fi, cv::Rect(48, 28, 3, 3), 0, FeatureOptions{})[11], 0.0f);
}

TEST(BlobDescriptors, NoiseEstimate) {
  for (double sigma : {2.0, 5.0}) {
    cv::Mat img(300, 300, CV_32F);
    cv::randn(img, 100, sigma);
    cv::Mat img8;
    img.convertTo(img8, CV_8U);
    // The difference to the 3 x 3 median of white noise has about 1.1 sigma.
    const double est = EstimateNoiseDn(img8);
    EXPECT_GT(est, 0.8 * sigma);
    EXPECT_LT(est, 1.5 * sigma);
  }
  EXPECT_EQ(ParseFeatureSet("grey+blob"), kGrey | kBlob);
  EXPECT_EQ(FeatureSetName(kBlob | kGabor), "gabor+blob");
}

}  // namespace
}  // namespace rovernav::roi
