// rovernav hazard, eval hazard, export costmap and export elevation as a user runs them, on a
// simulated tiny traverse: exit codes, the map_server pair, and the GeoTIFFs re-read with GDAL.
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/shared_scene.h"
#include "common/test_traverse.h"
#include "core/file_util.h"
#include "geometry/crs.h"
#include "geometry/geodesy.h"
#include "store/store.h"
#include "rovernav_binary.h"

namespace rovernav {
namespace {

namespace fs = std::filesystem;
using rovernav::testing::RunCommand;

using rovernav::testing::kBinary;

class HazardCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("hazard-cli"));
    // ctest's shared scene (tests/CMakeLists.txt), or the same command into scratch by hand.
    const auto scene = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny_no_orbital", *dir_ / "scene");
    scene_ = new fs::path(scene.dir);
    ASSERT_EQ(scene.simulation.exit_code, 0) << scene.simulation.err;
    store_ = new std::string((*dir_ / "store.sqlite").string());
    ASSERT_EQ(Run("ingest '" + (*scene_ / "traverse").string() + "'").exit_code, 0);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
    delete store_;
  }
  static testing::CommandResult Run(const std::string& args) {
    return RunCommand(kBinary + " --store '" + *store_ + "' " + args);
  }
  static fs::path* dir_;    // this suite's scratch space
  static fs::path* scene_;  // read only: shared by test processes
  static std::string* store_;
};
fs::path* HazardCliTest::dir_ = nullptr;
fs::path* HazardCliTest::scene_ = nullptr;
std::string* HazardCliTest::store_ = nullptr;

struct GeoTiff {
  int width = 0, height = 0;
  double gt[6] = {};
  std::string wkt;
  int has_nodata = 0;
  double nodata = 0;
};

GeoTiff ReadGeoTiff(const std::string& path) {
  GDALAllRegister();
  GeoTiff t;
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  if (ds == nullptr) return t;
  t.width = ds->GetRasterXSize();
  t.height = ds->GetRasterYSize();
  ds->GetGeoTransform(t.gt);
  t.wkt = ds->GetProjectionRef();
  t.nodata = ds->GetRasterBand(1)->GetNoDataValue(&t.has_nodata);
  GDALClose(ds);
  return t;
}

TEST_F(HazardCliTest, HazardEvalAndExports) {
  EXPECT_EQ(Run("hazard --traverse nowhere").exit_code, 1);
  EXPECT_EQ(Run("hazard --pose gps").exit_code, 2);
  std::ofstream(*dir_ / "c_nd.json") << R"({"grid": {"c_nd": 0.9}})";
  EXPECT_EQ(Run("hazard --config '" + (*dir_ / "c_nd.json").string() + "'").exit_code, 1);
  EXPECT_EQ(Run("eval hazard --truth '" + (*scene_ / "truth").string() + "'").exit_code, 1) << "nothing stored yet";
  EXPECT_EQ(Run("export costmap --out '" + (*dir_ / "cm").string() + "'").exit_code, 1);
  const auto no_maps = Run("export elevation --out '" + (*dir_ / "dem.tif").string() + "'");
  EXPECT_EQ(no_maps.exit_code, 1);
  EXPECT_NE(no_maps.err.find("run rovernav map first"), std::string::npos) << no_maps.err;

  const auto hazard = Run("hazard --pose truth");
  ASSERT_EQ(hazard.exit_code, 0) << hazard.err;
  EXPECT_NE(hazard.out.find("frames processed"), std::string::npos) << hazard.out;
  const auto eval = Run("eval hazard --json --truth '" + (*scene_ / "truth").string() + "'");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  const auto e = nlohmann::json::parse(eval.out);
  for (const char* key : {"precision", "recall", "f1_5", "missed_within_5m", "false_positives", "range_m", "height_error_m",
                          "recall_by_height_m"}) {
    EXPECT_TRUE(e.contains(key)) << key;
  }
  int by_height = 0;
  for (const auto& bin : e["recall_by_height_m"]) by_height += bin["truth"].get<int>();
  EXPECT_EQ(by_height, e["truth_rocks"].get<int>());
  EXPECT_GE(e["f1_5"].get<double>(), 0.0);
  EXPECT_LE(e["f1_5"].get<double>(), 1.0);
  EXPECT_EQ(e["depth_source"], "stereo");
  // Both rules with their counts: the strict rule's obstacles are the truth rocks above H; the
  // object-wise rule's (at least H + 5 cm) are a subset of them, and its don't-cares the rest.
  const auto& object = e["f1_5_counts"];
  const auto& strict = e["f1_5_strict_counts"];
  for (const char* key : {"tp", "fp", "fn", "dont_care", "precision", "recall", "missed_within_5m"}) {
    EXPECT_TRUE(object.contains(key)) << key;
    EXPECT_TRUE(strict.contains(key)) << key;
  }
  EXPECT_EQ(strict["tp"].get<int>() + strict["fn"].get<int>(), e["truth_rocks"].get<int>());
  EXPECT_EQ(object["tp"].get<int>() + object["fn"].get<int>() + object["dont_care"].get<int>(), e["truth_rocks"].get<int>());
  EXPECT_LE(object["fp"].get<int>(), strict["fp"].get<int>()) << "a don't-care hit is no false positive";
  EXPECT_EQ(e["recall"], object["recall"]);
  EXPECT_DOUBLE_EQ(e["dont_care_m"].get<double>(), 0.05);
  const auto bad_margin = Run("eval hazard --dont-care-m -1 --truth '" + (*scene_ / "truth").string() + "'");
  EXPECT_EQ(bad_margin.exit_code, 1);
  EXPECT_EQ(std::count(bad_margin.err.begin(), bad_margin.err.end(), '\n'), 1) << bad_margin.err;
  EXPECT_NE(bad_margin.err.find("--dont-care-m"), std::string::npos) << bad_margin.err;
  EXPECT_EQ(Run("eval hazard --truth '" + (*dir_ / "nowhere").string() + "'").exit_code, 1);

  const fs::path cm = *dir_ / "cm";
  const auto costmap = Run("export costmap --out '" + cm.string() + "'");
  ASSERT_EQ(costmap.exit_code, 0) << costmap.err;
  // map.yaml: the map_server keys, origin = the grid's south-west corner in the site frame.
  std::map<std::string, std::string> yaml;
  {
    std::istringstream in(ReadFileText(cm / "map.yaml"));
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      const auto colon = line.find(':');
      ASSERT_NE(colon, std::string::npos) << line;
      yaml[line.substr(0, colon)] = line.substr(colon + 2);
    }
  }
  EXPECT_NE(ReadFileText(cm / "map.yaml").find("\n# depths: stereo\n"), std::string::npos);
  EXPECT_EQ(yaml["image"], "map.pgm");
  EXPECT_EQ(yaml["negate"], "0");
  EXPECT_NEAR(std::stod(yaml["resolution"]), 0.1, 1e-9);
  ASSERT_EQ(yaml["origin"].front(), '[');
  double ox = 0, oy = 0, yaw = 1;
  ASSERT_EQ(std::sscanf(yaml["origin"].c_str(), "[%lf, %lf, %lf]", &ox, &oy, &yaw), 3);
  EXPECT_EQ(yaw, 0.0);
  const auto origin = Run("sql --csv \"SELECT origin_x_m, origin_y_m, width_cells, height_cells FROM hazard_frames LIMIT 1\"");
  std::istringstream rows(origin.out);
  std::string header, row;
  std::getline(rows, header);
  std::getline(rows, row);
  double sx = 0, sy = 0;
  int w = 0, h = 0;
  ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%d,%d", &sx, &sy, &w, &h), 4) << origin.out;
  EXPECT_NEAR(ox, sx, 1e-6);
  EXPECT_NEAR(oy, sy, 1e-6);
  // map.pgm: binary PGM of the grid's size.
  std::ifstream pgm(cm / "map.pgm", std::ios::binary);
  std::string magic;
  int pw = 0, ph = 0;
  pgm >> magic >> pw >> ph;
  EXPECT_EQ(magic, "P5");
  EXPECT_EQ(pw, w);
  EXPECT_EQ(ph, h);
  EXPECT_TRUE(fs::file_size(cm / "figure4.png") > 1000);

  // GeoTIFF: in the site's CRS (tiny is at Jezero: Mars equirectangular), covering the grid.
  const GeoTiff tif = ReadGeoTiff((cm / "costmap.tif").string());
  ASSERT_GT(tif.width, 0);
  EXPECT_EQ(tif.has_nodata, 1);
  EXPECT_EQ(tif.nodata, 255);
  EXPECT_NEAR(tif.gt[1], 0.1, 1e-9);
  EXPECT_NEAR(tif.gt[5], -0.1, 1e-9);
  const CrsConverter crs(tif.wkt);
  const store::Store store(*store_, store::OpenMode::kReadOnly);
  const store::SiteRecord site = const_cast<store::Store&>(store).ListSites().at(0);
  const SiteFrame frame(Ellipsoid{site.body, site.a_m, site.inv_f > 0 ? 1 / site.inv_f : 0},
                        Geodetic{site.origin_lat_deg, site.origin_lon_deg, site.origin_height_m});
  EXPECT_NE(crs.Name().find("quirectangular"), std::string::npos) << crs.Name();
  // The grid's centre lies inside the raster, within a cell of where the site frame puts it.
  const Geodetic centre = frame.ToGeodetic(Eigen::Vector3d(sx + 0.05 * w, sy + 0.05 * h, 0));
  const Eigen::Vector2d en = crs.ProjectedFromGeodetic(centre.lat_deg, centre.lon_deg);
  EXPECT_NEAR(en.x(), tif.gt[0] + 0.5 * tif.width * tif.gt[1], 0.1 * 2);
  EXPECT_NEAR(en.y(), tif.gt[3] + 0.5 * tif.height * tif.gt[5], 0.1 * 2);

  // export elevation after rovernav map: a Float32 DEM in the same CRS with nodata -32768.
  ASSERT_EQ(Run("map --pose truth --frames 0 1").exit_code, 0);
  fs::create_directories(*dir_ / "out");
  const auto dem = Run("export elevation --out '" + (*dir_ / "out/dem.tif").string() + "'");
  ASSERT_EQ(dem.exit_code, 0) << dem.err;
  EXPECT_NE(dem.out.find("2 maps"), std::string::npos) << dem.out;
  const GeoTiff d = ReadGeoTiff((*dir_ / "out/dem.tif").string());
  ASSERT_GT(d.width, 10);
  EXPECT_EQ(d.nodata, -32768);
  EXPECT_NE(CrsConverter(d.wkt).Name().find("quirectangular"), std::string::npos);
  EXPECT_LT(d.gt[1], 0.1);
}

}  // namespace
}  // namespace rovernav
