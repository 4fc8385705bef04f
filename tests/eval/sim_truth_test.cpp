#include "eval/sim_truth.h"

#include <gtest/gtest.h>

#include <array>

#include "geometry/crs.h"

namespace rovernav::eval {
namespace {

// A 0.25 m/px north-up raster in UTM 28N, and a rock of the given diameter centred on a pixel.
struct MatcherScene {
  static constexpr double kPixelM = 0.25;
  std::string wkt = UtmWgs84Wkt(28, true);
  std::array<double, 6> geotransform{340000.0, kPixelM, 0.0, 3130000.0, 0.0, -kPixelM};
  GeodeticToPixel to_pixel{wkt, geotransform};

  TruthRock RockAt(cv::Point pixel, double diameter_m) const {
    const Geodetic g = CrsConverter(wkt).GeodeticFromProjected(geotransform[0] + (pixel.x + 0.5) * kPixelM,
                                                               geotransform[3] - (pixel.y + 0.5) * kPixelM);
    TruthRock r;
    r.lat_deg = g.lat_deg;
    r.lon_deg = g.lon_deg;
    r.diameter_m = diameter_m;
    return r;
  }
};

TEST(RockMatcher, BoxGrownByAPixelAroundTheCentreAndNoLongerThanThreeDiameters) {
  const MatcherScene scene;
  const RockMatcher matcher({scene.RockAt({50, 40}, 0.5)}, 0.5, MatcherScene::kPixelM, scene.to_pixel, {100, 100});
  ASSERT_EQ(matcher.rocks().size(), 1u);
  EXPECT_EQ(matcher.rocks()[0].pixel, cv::Point(50, 40));
  const RockMatcher::Rock& rock = matcher.rocks()[0];
  EXPECT_TRUE(matcher.Matches(cv::Rect(49, 39, 3, 3), rock));
  // The rock's pixel one pixel outside the box (a shadow blob beside the rock) still matches...
  EXPECT_TRUE(matcher.Matches(cv::Rect(47, 37, 3, 3), rock));
  // ...two pixels outside does not.
  EXPECT_FALSE(matcher.Matches(cv::Rect(46, 36, 3, 3), rock));
  // 6 px = 1.5 m = 3 diameters is the longest box that matches; 7 px is a blob over several rocks.
  EXPECT_TRUE(matcher.Matches(cv::Rect(47, 39, 6, 2), rock));
  EXPECT_FALSE(matcher.Matches(cv::Rect(47, 39, 7, 2), rock));
  EXPECT_TRUE(matcher.MatchesAny(cv::Rect(49, 39, 3, 3)));
  EXPECT_FALSE(matcher.MatchesAny(cv::Rect(10, 10, 3, 3)));
}

TEST(RockMatcher, KeepsOnlyRocksOfTheSizeLimitInsideTheRaster) {
  const MatcherScene scene;
  const RockMatcher matcher({scene.RockAt({50, 40}, 0.49), scene.RockAt({50, 40}, 0.8), scene.RockAt({150, 40}, 0.8)}, 0.5,
                            MatcherScene::kPixelM, scene.to_pixel, {100, 100});
  ASSERT_EQ(matcher.rocks().size(), 1u);
  EXPECT_DOUBLE_EQ(matcher.rocks()[0].diameter_m, 0.8);
}

}  // namespace
}  // namespace rovernav::eval
