// GeoTransform against GDAL's own GDALApplyGeoTransform / GDALInvGeoTransform, and its one
// half-pixel convention: pixel (col, row) is centred on integer index coordinates.
#include "geometry/geo_transform.h"

#include <gdal.h>
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace rovernav {
namespace {

TEST(GeoTransform, CornersAreGdalsApplyGeoTransform) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> origin(-1e6, 1e6), size(0.05, 30), shear(-0.2, 0.2), px(-10, 5000);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<double, 6> t = {origin(rng), size(rng), trial % 2 ? shear(rng) : 0.0,
                               origin(rng), trial % 2 ? shear(rng) : 0.0, -size(rng)};
    const GeoTransform g(t);
    const double P = px(rng), L = px(rng);
    double x = 0, y = 0;
    GDALApplyGeoTransform(t.data(), P, L, &x, &y);
    const Eigen::Vector2d mine = g.ProjectedOfCorner(P, L);
    EXPECT_EQ(mine.x(), x);
    EXPECT_EQ(mine.y(), y);
    // The inverse: GDAL's inverse transform gives corner coordinates, half a pixel above ours.
    double inverse[6];
    ASSERT_TRUE(GDALInvGeoTransform(t.data(), inverse));
    double P_back = 0, L_back = 0;
    GDALApplyGeoTransform(inverse, x, y, &P_back, &L_back);
    const Eigen::Vector2d index = g.PixelOfProjected(x, y);
    EXPECT_NEAR(index.x(), P_back - 0.5, 1e-6);
    EXPECT_NEAR(index.y(), L_back - 0.5, 1e-6);
    EXPECT_NEAR(index.x(), P - 0.5, 1e-6);
    EXPECT_NEAR(index.y(), L - 0.5, 1e-6);
  }
}

TEST(GeoTransform, PixelIndicesAreCentres) {
  // 0.25 m/px north-up: pixel (0, 0) covers [1000, 1000.25) x (2000 - 0.25, 2000].
  const GeoTransform g({1000, 0.25, 0, 2000, 0, -0.25});
  EXPECT_EQ(g.ProjectedOfPixel(0, 0), Eigen::Vector2d(1000.125, 1999.875));
  EXPECT_EQ(g.ProjectedOfPixel(3, 1), Eigen::Vector2d(1000.875, 1999.625));
  EXPECT_EQ(g.PixelOfProjected(1000.875, 1999.625), Eigen::Vector2d(3, 1));
  // The raster's outer corner is half a pixel before pixel (0, 0)'s centre.
  EXPECT_EQ(g.PixelOfProjected(1000, 2000), Eigen::Vector2d(-0.5, -0.5));
  EXPECT_TRUE(g.north_up());
  EXPECT_FALSE(GeoTransform({0, 1, 0.1, 0, 0, -1}).north_up());
}

TEST(GeoTransform, RejectsSingularAndWrongSizes) {
  EXPECT_THROW(GeoTransform({0, 0, 0, 0, 0, -1}), InputError);
  EXPECT_THROW(GeoTransform({0, 1, 1, 0, 1, 1}), InputError);  // rows and columns parallel
  const std::vector<double> five = {0, 1, 0, 0, 0};
  EXPECT_THROW(GeoTransform::FromValues(five), InputError);
  const std::vector<double> six = {5, 1, 0, 7, 0, -1};
  EXPECT_EQ(GeoTransform::FromValues(six).values()[3], 7);
}

}  // namespace
}  // namespace rovernav
