// A whole simulated scene (tiny preset): files, georeferencing, ingest, determinism.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/file_util.h"
#include "geometry/camera.h"
#include "geometry/crs.h"
#include "geometry/transform.h"
#include "sim/simulator.h"
#include "sim/terrain.h"

namespace rovernav::sim {
namespace {

namespace fs = std::filesystem;

struct RockRow {
  std::int64_t id;
  double x, y, z_top, z_centre, lat, lon, diameter, height;
  int visible;
};

std::vector<RockRow> ReadRocks(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<RockRow> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() != 13) continue;
    rows.push_back({std::stoll(line.substr(0, line.find(','))), v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], static_cast<int>(v[11])});
  }
  return rows;
}

Rigid3d Pose(const nlohmann::json& j) {
  const auto& p = j.at("position");
  const auto& q = j.at("quaternion_wxyz");
  return MakeRigid(Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
}

PinholeIntrinsics Intrinsics(const nlohmann::json& j) {
  PinholeIntrinsics in;
  in.width = j.at("width");
  in.height = j.at("height");
  in.fx = j.at("fx");
  in.fy = j.at("fy");
  in.cx = j.at("cx");
  in.cy = j.at("cy");
  return in;
}

SimOptions TestOptions(std::uint64_t seed) {
  SimOptions o = Preset("tiny");
  o.seed = seed;
  o.path.length_m = 1.0;
  o.imaging.max_range_m = 12;
  o.orbital.margin_m = 8;  // enough metre-sized rocks for the DEM check
  return o;
}

class SceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("rovernav_sim_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    summary_ = Simulate(TestOptions(7), root_ / "a", 2);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
  static SimulationSummary summary_;
};
fs::path SceneTest::root_;
SimulationSummary SceneTest::summary_;

TEST_F(SceneTest, WritesEveryDocumentedFile) {
  const fs::path a = root_ / "a";
  EXPECT_EQ(summary_.frames, 3);
  for (const char* f : {"traverse/traverse.json", "orbital/ortho.tif", "orbital/dem.tif", "truth/truth.json",
                        "truth/rocks.csv", "truth/outcrops.json", "truth/ortho_labels.tif",
                        "traverse/locam/000000_L.png", "traverse/navcam/000002_R.png", "truth/depth/locam/000001.tif",
                        "truth/labels/navcam/000000_L.png", "truth/depth/navcam/000002_R.tif"})
    EXPECT_TRUE(fs::exists(a / f)) << f;
  const cv::Mat depth = cv::imread((a / "truth/depth/locam/000000.tif").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_32F);
  // The right camera's depth: the same scene from 0.1-0.2 m to the side, so about the same depths.
  const cv::Mat depth_right = cv::imread((a / "truth/depth/locam/000000_R.tif").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth_right.type(), CV_32F);
  ASSERT_EQ(depth_right.size(), depth.size());
  EXPECT_NEAR(cv::mean(depth_right)[0], cv::mean(depth)[0], 0.1 * cv::mean(depth)[0]);
  EXPECT_GT(cv::norm(depth_right, depth, cv::NORM_L1), 0) << "not the left map again";
  EXPECT_EQ(depth.cols, 160);
  double min_depth, max_depth;
  cv::minMaxLoc(depth, &min_depth, &max_depth);
  EXPECT_GE(min_depth, 0);
  EXPECT_GT(max_depth, 1.0);
  const nlohmann::json truth = nlohmann::json::parse(ReadFileText(a / "truth/truth.json"));
  EXPECT_EQ(truth.at("frames").size(), 6u);
  EXPECT_NEAR(truth.at("sun").at("elevation_deg").get<double>(), 35, 1e-12);
}

TEST_F(SceneTest, OrthoOpensInGdalWithAMarsCrs) {
  GDALAllRegister();
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen((root_ / "a/orbital/ortho.tif").string().c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  ASSERT_NE(srs, nullptr);
  EXPECT_TRUE(srs->IsProjected());
  EXPECT_NEAR(srs->GetSemiMajor(), 3396190, 1e-6);
  EXPECT_NEAR(srs->GetInvFlattening(), 0, 1e-9);
  double gt[6];
  ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
  EXPECT_NEAR(gt[1], 0.25, 1e-12);
  EXPECT_NEAR(gt[5], -0.25, 1e-12);
  GDALClose(ds);
}

TEST_F(SceneTest, TraverseIngestsWithNoError) {
  if (!fs::exists(ROVERNAV_BINARY)) GTEST_SKIP() << "build the rovernav target first (" << ROVERNAV_BINARY << ")";
  const fs::path store = root_ / "store.sqlite";
  const std::string command = std::string(ROVERNAV_BINARY) + " --store " + store.string() + " ingest " +
                              (root_ / "a/traverse").string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

// Rocks' centre tops project where the camera model says: the rendered depth there is the
// distance to the rock and the label says rock.
TEST_F(SceneTest, KnownRocksProjectWhereTheCameraModelSays) {
  const fs::path a = root_ / "a";
  const nlohmann::json traverse = nlohmann::json::parse(ReadFileText(a / "traverse/traverse.json"));
  const nlohmann::json& rig = traverse.at("rigs").at(0);
  ASSERT_EQ(rig.at("name"), "locam");
  const PinholeCamera camera(Intrinsics(rig.at("left")));
  const Rigid3d T_site_left = Pose(traverse.at("frames").at(0).at("truth_pose")) * Pose(rig.at("T_body_left"));
  const cv::Mat depth = cv::imread((a / "truth/depth/locam/000000.tif").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat label = cv::imread((a / "truth/labels/locam/000000_L.png").string(), cv::IMREAD_UNCHANGED);
  // The rocks' shapes come from the scene's terrain (rocks.csv gives position and size only).
  const Terrain terrain(TestOptions(7));
  std::vector<Rock> rocks;
  for (std::int64_t iy = -3; iy <= 2; ++iy)
    for (std::int64_t ix = -3; ix <= 2; ++ix)
      for (const Rock& k : terrain.RocksInCell(ix, iy)) rocks.push_back(k);
  int tried = 0, hit = 0;
  for (const RockRow& r : ReadRocks(a / "truth/rocks.csv")) {
    if (r.diameter < 0.3) continue;
    // A point on the rock's face toward the camera (its top is a silhouette at grazing views).
    const Eigen::Vector3d c = T_site_left.translation();
    const Eigen::Vector2d toward = (Eigen::Vector2d(c.x(), c.y()) - Eigen::Vector2d(r.x, r.y)).normalized();
    const Eigen::Vector2d face = Eigen::Vector2d(r.x, r.y) + 0.2 * r.diameter * toward;
    const auto it = std::find_if(rocks.begin(), rocks.end(), [&](const Rock& k) { return k.id == r.id; });
    if (it == rocks.end()) continue;
    const double above = it->SurfaceAbove(face.x(), face.y());
    if (above <= 0) continue;
    const Eigen::Vector3d p = T_site_left.inverse() * Eigen::Vector3d(face.x(), face.y(), it->base_z_m + above);
    const auto px = camera.Project(p);
    if (!px || p.z() > 6 || px->x() < 2 || px->y() < 2 || px->x() > camera.width() - 3 || px->y() > camera.height() - 3)
      continue;
    // Within 1 px (as for the orthoimage): the face point of a low rock seen from 0.5 m sits close
    // to its top silhouette, where the mesh's 4 cm posts move the edge by a pixel.
    const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
    const double tolerance_m = 0.03 * p.z() + 0.02;
    bool found = false, occluded = true;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const float d = depth.at<float>(v + dv, u + du);
        found = found || (label.at<std::uint8_t>(v + dv, u + du) == 1 && std::abs(d - p.z()) < tolerance_m);
        occluded = occluded && d > 0 && d < p.z() - tolerance_m;
      }
    if (occluded) continue;  // a nearer rock or ridge hides it: nothing to check
    ++tried;
    hit += found;
  }
  ASSERT_GE(tried, 3);
  EXPECT_GE(hit, 0.8 * tried) << hit << " of " << tried;
}

// Rocks appear in the orthoimage labels and the DEM at their georeferenced position within 1 px.
TEST_F(SceneTest, RocksAppearInOrthoAndDemAtTheirGeoreferencedPosition) {
  const fs::path a = root_ / "a";
  GDALAllRegister();
  auto open = [](const fs::path& p) { return static_cast<GDALDataset*>(GDALOpen(p.string().c_str(), GA_ReadOnly)); };
  GDALDataset* labels = open(a / "truth/ortho_labels.tif");
  GDALDataset* dem = open(a / "orbital/dem.tif");
  ASSERT_NE(labels, nullptr);
  ASSERT_NE(dem, nullptr);
  char* wkt = nullptr;
  labels->GetSpatialRef()->exportToWkt(&wkt);
  const CrsConverter crs(wkt);
  CPLFree(wkt);
  double lgt[6], dgt[6];
  labels->GetGeoTransform(lgt);
  dem->GetGeoTransform(dgt);
  const int lw = labels->GetRasterXSize(), lh = labels->GetRasterYSize();
  std::vector<std::uint8_t> lab(static_cast<std::size_t>(lw) * lh);
  ASSERT_EQ(labels->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, lw, lh, lab.data(), lw, lh, GDT_Byte, 0, 0), CE_None);
  const int dw = dem->GetRasterXSize(), dh = dem->GetRasterYSize();
  std::vector<float> h(static_cast<std::size_t>(dw) * dh);
  ASSERT_EQ(dem->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, dw, dh, h.data(), dw, dh, GDT_Float32, 0, 0), CE_None);
  int ortho_tried = 0, ortho_hit = 0, dem_tried = 0, dem_hit = 0;
  for (const RockRow& r : ReadRocks(a / "truth/rocks.csv")) {
    const Eigen::Vector2d en = crs.ProjectedFromGeodetic(r.lat, r.lon);
    if (r.diameter >= 0.5) {
      const double c = (en.x() - lgt[0]) / lgt[1] - 0.5, l = (en.y() - lgt[3]) / lgt[5] - 0.5;
      const int ci = static_cast<int>(std::lround(c)), li = static_cast<int>(std::lround(l));
      if (ci >= 1 && li >= 1 && ci < lw - 1 && li < lh - 1) {
        ++ortho_tried;
        bool found = false;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) found = found || lab[static_cast<std::size_t>(li + dy) * lw + ci + dx] == 1;
        ortho_hit += found;
      }
    }
    if (r.diameter >= 0.7 && r.height >= 0.3) {
      const double c = (en.x() - dgt[0]) / dgt[1] - 0.5, l = (en.y() - dgt[3]) / dgt[5] - 0.5;
      const int ci = static_cast<int>(std::lround(c)), li = static_cast<int>(std::lround(l));
      if (ci < 3 || li < 3 || ci >= dw - 3 || li >= dh - 3) continue;
      ++dem_tried;
      // The DEM's local maximum above the 5x5 window's best-fit plane sits within a post of the rock.
      Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
      Eigen::Vector3d atb = Eigen::Vector3d::Zero();
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const Eigen::Vector3d row(dx, dy, 1);
          ata += row * row.transpose();
          atb += row * h[static_cast<std::size_t>(li + dy) * dw + ci + dx];
        }
      const Eigen::Vector3d plane = ata.ldlt().solve(atb);
      int best_dx = 0, best_dy = 0;
      double best = -1e30;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const double value = h[static_cast<std::size_t>(li + dy) * dw + ci + dx] - plane.dot(Eigen::Vector3d(dx, dy, 1));
          if (value > best) {
            best = value;
            best_dx = dx;
            best_dy = dy;
          }
        }
      dem_hit += std::abs(best_dx) <= 1 && std::abs(best_dy) <= 1;
    }
  }
  GDALClose(labels);
  GDALClose(dem);
  ASSERT_GE(ortho_tried, 10);
  EXPECT_GE(ortho_hit, 0.9 * ortho_tried) << ortho_hit << " of " << ortho_tried;
  ASSERT_GE(dem_tried, 2);
  EXPECT_GE(dem_hit, 0.75 * dem_tried) << dem_hit << " of " << dem_tried;
}

std::string FileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST_F(SceneTest, SameSeedGivesIdenticalBytesAnotherSeedDiffers) {
  Simulate(TestOptions(7), root_ / "b", 1);  // another thread count too
  Simulate(TestOptions(8), root_ / "c", 2);
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root_ / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), root_ / "a");
    ASSERT_TRUE(fs::exists(root_ / "b" / rel)) << rel;
    EXPECT_EQ(FileBytes(entry.path()), FileBytes(root_ / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 30);
  for (const char* f : {"traverse/locam/000000_L.png", "orbital/ortho.tif", "truth/rocks.csv"})
    EXPECT_NE(FileBytes(root_ / "a" / f), FileBytes(root_ / "c" / f)) << f;
}

}  // namespace
}  // namespace rovernav::sim
