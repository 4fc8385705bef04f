// Orbital tiles as the algorithms take them: 8-bit images and DEM samples.
#include "io/orbital_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <tuple>

#include "common/test_traverse.h"
#include "core/error.h"
#include "geometry/crs.h"
#include "io/geotiff.h"
#include "io/raster.h"

namespace rovernav::io {
namespace {

TEST(OrbitalImage8, StretchesDeepImagesBetweenThePercentiles) {
  cv::Mat eight(2, 2, CV_8U, cv::Scalar(7));
  EXPECT_EQ(cv::countNonZero(OrbitalImage8(eight) != eight), 0) << "8-bit as it is";
  cv::Mat deep(1, 101, CV_32F);
  for (int i = 0; i <= 100; ++i) deep.at<float>(0, i) = 1000.0f + 10.0f * i;
  deep.at<float>(0, 50) = -3.4e38f;  // an ISIS special pixel
  const cv::Mat out = OrbitalImage8(deep);
  ASSERT_EQ(out.type(), CV_8U);
  EXPECT_EQ(out.at<std::uint8_t>(0, 0), 0);      // below the 1st percentile
  EXPECT_EQ(out.at<std::uint8_t>(0, 100), 255);  // above the 99th
  EXPECT_EQ(out.at<std::uint8_t>(0, 50), 0) << "special pixel";
  EXPECT_GT(out.at<std::uint8_t>(0, 60), out.at<std::uint8_t>(0, 40));
}

TEST(SampleDem, BilinearBetweenPostCentresAndNothingOutside) {
  // 1 m posts: post (c, r) centred at (100.5 + c, 199.5 - r); height 10 c + r.
  cv::Mat dem(3, 4, CV_32F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) dem.at<float>(r, c) = static_cast<float>(10 * c + r);
  const GeoTransform geo({100, 1, 0, 200, 0, -1});
  EXPECT_DOUBLE_EQ(*SampleDem(dem, geo, 101.5, 198.5), 11);
  EXPECT_DOUBLE_EQ(*SampleDem(dem, geo, 102.0, 198.5), 16) << "halfway between posts 1 and 2";
  EXPECT_DOUBLE_EQ(*SampleDem(dem, geo, 100.2, 199.9), 0) << "inside the outer half post: clamped";
  EXPECT_FALSE(SampleDem(dem, geo, 99.9, 199.0)) << "outside the footprint";
  dem.at<float>(1, 1) = NAN;
  EXPECT_FALSE(SampleDem(dem, geo, 101.7, 198.7)) << "next to a no-data post";
  dem.at<float>(1, 1) = -32768;
  EXPECT_FALSE(SampleDem(dem, geo, 101.7, 198.7));
}

// The sun of an orthoimage from its metadata items SUN_AZIMUTH and SUN_ELEVATION (the simulator
// writes them); none without them; a value that is not an angle is refused naming file and item.
TEST(RasterInfo, ReadsTheSunFromTheImagesMetadata) {
  const std::filesystem::path dir = rovernav::testing::MakeScratchDir("raster-sun");
  const std::string crs = MarsEquirectangularWkt(77.5, 18.4);
  const cv::Mat pixels(4, 6, CV_8U, cv::Scalar(90));
  const auto write = [&](const std::string& name, const char* azimuth, const char* elevation) {
    const std::string path = (dir / name).string();
    GeoTiffWriter writer(path, pixels.cols, pixels.rows, CV_8UC1, {0, 0.25, 0, 0, 0, -0.25}, crs);
    writer.WriteRows(0, pixels);
    if (azimuth) writer.SetMetadataItem("SUN_AZIMUTH", azimuth);
    if (elevation) writer.SetMetadataItem("SUN_ELEVATION", elevation);
    writer.Close();
    return path;
  };
  const RasterInfo sun = ReadRasterInfo(write("sun.tif", "20.000000", "35"));
  ASSERT_TRUE(sun.sun_azimuth_deg && sun.sun_elevation_deg);
  EXPECT_DOUBLE_EQ(*sun.sun_azimuth_deg, 20.0);
  EXPECT_DOUBLE_EQ(*sun.sun_elevation_deg, 35.0);
  const RasterInfo none = ReadRasterInfo(write("none.tif", nullptr, nullptr));
  EXPECT_FALSE(none.sun_azimuth_deg || none.sun_elevation_deg);
  for (const auto& [azimuth, elevation, item] :
       {std::tuple{"east", "35", "SUN_AZIMUTH"}, std::tuple{"20", "95", "SUN_ELEVATION"}, std::tuple{"20x", "35", "SUN_AZIMUTH"}}) {
    const std::string path = write("bad.tif", azimuth, elevation);
    try {
      ReadRasterInfo(path);
      ADD_FAILURE() << azimuth << " " << elevation;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": metadata item " + item), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rovernav::io
