// rovernav export gpkg / mmgis / kml as a user runs them, on a simulated tiny traverse with its
// orbital tile and no other stage run: exit codes, one-line errors naming the file, nothing
// written on error, and outputs that GDAL/OGR and the MMGIS reader open.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/shared_scene.h"
#include "common/test_traverse.h"
#include "core/file_util.h"

namespace {

namespace fs = std::filesystem;
using rovernav::testing::RunCommand;
const std::string kBinary = ROVERNAV_BINARY;

class ExportGisCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("export-gis-cli"));
    const auto shared = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny_no_navcam", *dir_ / "scene");
    ASSERT_EQ(shared.simulation.exit_code, 0) << shared.simulation.err;
    const std::string scene = shared.dir.string();
    ASSERT_EQ(Run("ingest '" + scene + "/traverse'").exit_code, 0);
    ASSERT_EQ(Run("ingest-orbital '" + scene + "/orbital/ortho.tif' --dem '" + scene + "/orbital/dem.tif'").exit_code, 0);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static rovernav::testing::CommandResult Run(const std::string& args) {
    return RunCommand(kBinary + " --store '" + (*dir_ / "s.sqlite").string() + "' " + args);
  }
  static std::string Out(const std::string& name) {
    std::string quoted = "'";
    quoted += (*dir_ / "out" / name).string();
    quoted += "'";
    return quoted;
  }
  static inline fs::path* dir_ = nullptr;
};

TEST_F(ExportGisCliTest, BadInputIsOneLineExitOneAndWritesNothing) {
  fs::create_directories(*dir_ / "out");
  auto expect_error = [&](const std::string& args, const std::string& names) {
    const auto r = Run(args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  };
  expect_error("export gpkg --out " + Out("nodir/x.gpkg"), "nodir does not exist");
  expect_error("export gpkg --out " + Out("x.geojson"), "x.geojson: the file name must end in .gpkg");
  expect_error("export gpkg --out " + Out("x.gpkg") + " --traverse nowhere", "nowhere");
  expect_error("export gpkg --out " + Out("x.gpkg") + " --tile 42", "no orbital tile with id 42");
  expect_error("export gpkg --out " + Out("x.gpkg") + " --tile 1", "tile 1 is a dem, not an orthoimage");
  expect_error("export kml --out " + Out("x.kmz"), "x.kmz: the file name must end in .kml");
  expect_error("export kml --out " + Out("nodir/x.kml"), "nodir does not exist");
  expect_error("export kml --out " + Out("x.kml") + " --traverse nowhere", "nowhere");
  expect_error("export mmgis --out " + Out("nodir/deeper"), "nodir does not exist");
  expect_error("export mmgis --out " + Out("m") + " --traverse nowhere", "nowhere");
  EXPECT_TRUE(fs::is_empty(*dir_ / "out"));
  EXPECT_EQ(Run("export gpkg").exit_code, 2) << "--out is required: usage";
}

TEST_F(ExportGisCliTest, ExportsWithOnlyPriorAndTruthPoses) {
  fs::create_directories(*dir_ / "ok");
  const std::string gpkg = (*dir_ / "ok" / "t.gpkg").string();
  auto r = Run("export gpkg --out '" + gpkg + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("the site's CRS: no tile"), std::string::npos) << r.out;
  r = Run("export gpkg --tile 2 --out '" + gpkg + "'");  // over the first: replaced whole
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(tile 2)"), std::string::npos) << r.out;
  GDALAllRegister();
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpenEx(gpkg.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  ASSERT_NE(ds, nullptr);
  EXPECT_EQ(ds->GetLayerCount(), 6);
  const auto frames = Run("sql --csv \"SELECT COUNT(*) FROM frames\"");
  const int n = std::stoi(frames.out.substr(frames.out.find('\n') + 1));
  EXPECT_EQ(ds->GetLayerByName("poses")->GetFeatureCount(), 2 * n) << "prior and truth per frame";
  EXPECT_EQ(ds->GetLayerByName("trajectory")->GetFeatureCount(), 2);
  const auto rois = Run("sql --csv \"SELECT COUNT(*) FROM orbital_rois\"");
  EXPECT_EQ(ds->GetLayerByName("orbital_rois")->GetFeatureCount(), std::stoi(rois.out.substr(rois.out.find('\n') + 1)));
  EXPECT_DOUBLE_EQ(ds->GetLayer(0)->GetSpatialRef()->GetSemiMajor(), 3396190.0);
  GDALClose(ds);

  r = Run("export kml --out '" + (*dir_ / "ok" / "t.kml").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 trajectories, 0 landmarks"), std::string::npos) << r.out;
  r = Run("export mmgis --out '" + (*dir_ / "ok" / "mmgis").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(n) + " waypoints"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(prior poses)"), std::string::npos) << r.out;
  const auto entry = nlohmann::json::parse(rovernav::ReadFileText(*dir_ / "ok" / "mmgis" / "tiny-s1_layer.json"));
  EXPECT_EQ(entry["type"], "header");
  // Only the outputs: no temporary files left beside them.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(*dir_ / "ok")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"mmgis", "t.gpkg", "t.kml"}));
}

}  // namespace
