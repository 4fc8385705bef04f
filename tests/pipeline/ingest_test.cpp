// Ingest of traverses and orbital rasters: the happy path, idempotence, and every bad input
// leaving the store exactly as it was.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/cahvor_traverse.h"
#include "common/test_traverse.h"
#include "core/error.h"
#include "core/file_util.h"
#include "io/traverse_manifest.h"
#include "pipeline/info.h"
#include "pipeline/ingest.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class IngestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = rovernav::testing::MakeScratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    traverse_dir_ = dir_ / "traverse";
    store_path_ = (dir_ / "store.sqlite").string();
    rovernav::testing::WriteTestTraverse(traverse_dir_, {});
  }
  void TearDown() override { fs::remove_all(dir_); }

  IngestSummary Ingest() {
    store::Store store(store_path_);
    IngestOptions options;
    options.show_progress = false;
    options.batch_frames = 2;
    return IngestTraverse(store, traverse_dir_, options);
  }

  json Manifest() { return json::parse(ReadFileText(traverse_dir_ / "traverse.json")); }
  void WriteManifest(const json& manifest) {
    std::ofstream(traverse_dir_ / "traverse.json") << manifest.dump(1);
  }

  // Ingests a good traverse, applies `damage`, and checks that ingest fails with a message
  // containing every fragment while the store stays as it was.
  void ExpectRejected(const std::function<void()>& damage, const std::vector<std::string>& fragments,
                      bool ingest_first = true) {
    if (ingest_first) {
      rovernav::testing::WriteTestTraverse(dir_ / "other", {.name = "other"});
      store::Store store(store_path_);
      IngestOptions options;
      options.show_progress = false;
      IngestTraverse(store, dir_ / "other", options);
    }
    const std::string before = rovernav::testing::StoreFingerprint(store_path_);
    damage();
    try {
      Ingest();
      FAIL() << "ingest accepted bad input";
    } catch (const InputError& e) {
      for (const std::string& fragment : fragments) {
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << "message: " << e.what();
      }
    }
    EXPECT_EQ(rovernav::testing::StoreFingerprint(store_path_), before) << "store changed";
  }

  fs::path dir_, traverse_dir_;
  std::string store_path_;
};

TEST_F(IngestTest, IngestsEveryFrameWithItsMetadata) {
  const IngestSummary summary = Ingest();
  EXPECT_EQ(summary.frames_added, 4);
  EXPECT_TRUE(summary.traverse_was_new);
  store::Store store(store_path_, store::OpenMode::kReadOnly);
  const auto frames = store.ListFrames(summary.traverse_id);
  ASSERT_EQ(frames.size(), 4u);
  const store::FrameRecord frame = store.GetFrame(frames[2].id);
  EXPECT_EQ(frame.left_image, ReadFileBytes(traverse_dir_ / "locam/0002_L.png"));
  EXPECT_EQ(frame.width, 64);
  EXPECT_EQ(frame.height, 48);
  EXPECT_EQ(frame.bit_depth, 8);
  EXPECT_EQ(frame.channels, 1);
  ASSERT_TRUE(frame.T_site_body_truth);
  EXPECT_NEAR(frame.T_site_body_truth->translation().x(), 1.0, 1e-12);
  const StoreSummary info = SummarizeStore(store);
  ASSERT_EQ(info.traverses.size(), 1u);
  EXPECT_EQ(info.traverses[0].sols, (std::vector<int>{1, 2}));
  EXPECT_NE(FormatStoreSummary(info).find("rig locam: 4 frames"), std::string::npos);
}

TEST_F(IngestTest, SecondIngestAddsNothing) {
  Ingest();
  const std::string before = rovernav::testing::StoreFingerprint(store_path_);
  const IngestSummary again = Ingest();
  EXPECT_EQ(again.frames_added, 0);
  EXPECT_EQ(again.frames_already_stored, 4);
  EXPECT_FALSE(again.traverse_was_new);
  EXPECT_EQ(rovernav::testing::StoreFingerprint(store_path_), before);
}

TEST_F(IngestTest, SixteenBitColourAndTiffImagesAreAccepted) {
  json manifest = Manifest();
  cv::Mat colour16(48, 64, CV_16UC3);
  cv::randu(colour16, 0, 65535);
  cv::imwrite((traverse_dir_ / "locam/0000_L.png").string(), colour16);
  cv::imwrite((traverse_dir_ / "locam/0000_R.png").string(), colour16);
  cv::Mat grey(48, 64, CV_8U);
  cv::randu(grey, 0, 255);
  cv::imwrite((traverse_dir_ / "locam/0001_L.tif").string(), grey);
  cv::imwrite((traverse_dir_ / "locam/0001_R.pgm").string(), grey);
  manifest["frames"][1]["left"] = "locam/0001_L.tif";
  manifest["frames"][1]["right"] = "locam/0001_R.pgm";
  WriteManifest(manifest);
  const IngestSummary summary = Ingest();
  store::Store store(store_path_, store::OpenMode::kReadOnly);
  const auto frames = store.ListFrames(summary.traverse_id);
  const store::FrameRecord first = store.GetFrame(frames[0].id);
  EXPECT_EQ(first.bit_depth, 16);
  EXPECT_EQ(first.channels, 3);
}

TEST_F(IngestTest, RejectsTruncatedImage) {
  ExpectRejected([&] {
    auto bytes = ReadFileBytes(traverse_dir_ / "locam/0003_L.png");
    bytes.resize(bytes.size() / 2);
    std::ofstream(traverse_dir_ / "locam/0003_L.png", std::ios::binary).write(reinterpret_cast<char*>(bytes.data()), bytes.size());
  }, {"0003_L.png", "truncated"});
}

TEST_F(IngestTest, RejectsUnreadableImage) {
  ExpectRejected([&] { std::ofstream(traverse_dir_ / "locam/0001_R.png") << "not an image at all"; },
                 {"0001_R.png", "not a PNG, PGM or TIFF"});
}

TEST_F(IngestTest, RejectsMissingRightImage) {
  ExpectRejected([&] { fs::remove(traverse_dir_ / "locam/0002_R.png"); }, {"0002_R.png", "missing right image"});
}

TEST_F(IngestTest, RejectsLeftRightSizeMismatch) {
  ExpectRejected([&] {
    cv::Mat smaller(40, 64, CV_8U, cv::Scalar(9));
    cv::imwrite((traverse_dir_ / "locam/0001_R.png").string(), smaller);
  }, {"0001_R.png", "64x40", "64x48"});
}

TEST_F(IngestTest, RejectsNanCalibration) {
  ExpectRejected([&] {
    json manifest = Manifest();
    manifest["rigs"][0]["left"]["fx"] = nullptr;  // how NaN comes out of JSON writers
    WriteManifest(manifest);
  }, {"traverse.json", "rigs[0].left", "fx"});
}

TEST_F(IngestTest, RejectsNonPositiveFocalLength) {
  ExpectRejected([&] {
    json manifest = Manifest();
    manifest["rigs"][0]["right"]["fy"] = -3.0;
    WriteManifest(manifest);
  }, {"traverse.json", "rigs[0].right", "focal"});
}

TEST_F(IngestTest, RejectsPathEscapingTheTraverse) {
  ExpectRejected([&] {
    json manifest = Manifest();
    manifest["frames"][1]["left"] = "../elsewhere/0001_L.png";
    WriteManifest(manifest);
  }, {"frames[1].left", "escapes the traverse directory"});
}

TEST_F(IngestTest, RejectsAbsolutePath) {
  ExpectRejected([&] {
    json manifest = Manifest();
    manifest["frames"][0]["right"] = (traverse_dir_ / "locam/0000_R.png").string();
    WriteManifest(manifest);
  }, {"frames[0].right", "absolute"});
}

TEST_F(IngestTest, RejectsDuplicateFrames) {
  ExpectRejected([&] {
    json manifest = Manifest();
    manifest["frames"][2]["timestamp_s"] = manifest["frames"][1]["timestamp_s"];
    WriteManifest(manifest);
  }, {"frames[2]", "duplicate frame"});
}

TEST_F(IngestTest, RejectsTimestampsGoingBackwards) {
  ExpectRejected([&] {
    json manifest = Manifest();
    manifest["frames"][3]["timestamp_s"] = 5.0;
    WriteManifest(manifest);
  }, {"frames[3]", "backwards"});
}

TEST_F(IngestTest, RejectsMalformedManifest) {
  ExpectRejected([&] { std::ofstream(traverse_dir_ / "traverse.json") << "{ \"name\": "; }, {"traverse.json", "JSON"});
}

TEST_F(IngestTest, RejectsMissingManifest) {
  ExpectRejected([&] { fs::remove(traverse_dir_ / "traverse.json"); }, {"traverse.json", "missing"});
}

TEST_F(IngestTest, RejectsImageOfAnotherSizeThanTheCalibration) {
  ExpectRejected([&] {
    json manifest = Manifest();
    manifest["rigs"][0]["left"]["width"] = 640;
    WriteManifest(manifest);
  }, {"0000_L.png", "calibration is 640x48"});
}

TEST_F(IngestTest, RejectsChangedImagesOfAStoredFrame) {
  Ingest();
  ExpectRejected([&] {
    cv::Mat other(48, 64, CV_8U, cv::Scalar(1));
    cv::imwrite((traverse_dir_ / "locam/0001_L.png").string(), other);
  }, {"0001_L.png", "already stored with different images"}, false);
}

TEST_F(IngestTest, RejectsARigWhoseCalibrationChanged) {
  Ingest();
  ExpectRejected([&] {
    json manifest = Manifest();
    manifest["rigs"][0]["left"]["cx"] = 30.0;
    WriteManifest(manifest);
  }, {"rig 'locam'", "different calibration"}, false);
}

// A rig of CAHVOR eyes in the body frame (the test images stand for distorted ones).
TEST_F(IngestTest, IngestsACahvorRigAndRefusesItsBadModels) {
  const StereoRig pinhole = *io::ReadTraverseManifest(traverse_dir_).FindRig("locam");
  const rovernav::testing::CahvorEyes eyes = rovernav::testing::CahvorEyesOf(pinhole, Eigen::Vector3d(0, -0.05, 0));
  json manifest = Manifest();
  manifest["rigs"][0] = {{"name", "locam"}, {"left", CahvModelToJson(eyes.left)}, {"right", CahvModelToJson(eyes.right)}};
  const json good = manifest;
  { store::Store created(store_path_); }  // an empty store, which every refusal below leaves empty

  // A CAHV-family rig's pose is in its vectors: a T_body_left beside them is refused.
  ExpectRejected([&] {
    json bad = good;
    bad["rigs"][0]["T_body_left"] = {{"position", {0, 0, 0}}, {"quaternion_wxyz", {1, 0, 0, 0}}};
    WriteManifest(bad);
  }, {"traverse.json", "rigs[0].T_body_left", "not allowed for CAHV-family cameras"}, false);
  ExpectRejected([&] {
    json bad = good;
    bad["rigs"][0]["left"]["R"] = {0.0, -0.05};
    WriteManifest(bad);
  }, {"traverse.json", "rigs[0].left", "vector R has 2 components, expected 3"}, false);
  ExpectRejected([&] {
    json bad = good;
    bad["rigs"][0]["right"].erase("V");
    WriteManifest(bad);
  }, {"traverse.json", "rigs[0].right", "vector V is missing"}, false);
  ExpectRejected([&] {
    json bad = good;
    bad["rigs"][0]["right"]["width"] = 32;
    WriteManifest(bad);
  }, {"traverse.json", "rigs[0]", "different image sizes"}, false);

  WriteManifest(good);
  const IngestSummary summary = Ingest();
  EXPECT_EQ(summary.frames_added, 4);
  store::Store store(store_path_, store::OpenMode::kReadOnly);
  const store::RigRecord rig = store.PrimaryRig(store.ResolveTraverse(""));
  ASSERT_TRUE(rig.rig.left_model);
  EXPECT_EQ(CahvModelToJson(*rig.rig.left_model), CahvModelToJson(eyes.left)) << "stored as given";
  EXPECT_EQ(rig.rig.left.width, 64);
  EXPECT_EQ(Ingest().frames_already_stored, 4) << "the same CAHVOR rig again";
  // The same rig with other radial terms is another calibration.
  ExpectRejected([&] {
    json changed = good;
    changed["rigs"][0]["left"]["R"] = {0.0, -0.06, 0.0};
    changed["rigs"][0]["right"]["R"] = {0.0, -0.06, 0.0};
    WriteManifest(changed);
  }, {"rig 'locam'", "different calibration"}, false);
}

// Orbital rasters written with GDAL in the test.
void WriteGeoTiff(const fs::path& path, double origin_x, double origin_y, bool georeferenced, int size = 32) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* dataset = driver->Create(path.string().c_str(), size, size, 1, GDT_Byte, nullptr);
  if (georeferenced) {
    double geotransform[6] = {origin_x, 0.25, 0, origin_y, 0, -0.25};
    dataset->SetGeoTransform(geotransform);
    OGRSpatialReference srs;
    srs.SetProjCS("Mars equirectangular");
    srs.SetGeogCS("Mars 2000", "D_Mars_2000", "Mars_2000_IAU_IAG", 3396190.0, 0.0);
    srs.SetEquirectangular2(0.0, 77.45, 0.0, 0.0, 0.0);
    dataset->SetSpatialRef(&srs);
  }
  std::vector<std::uint8_t> pixels(size * size, 100);
  ASSERT_EQ(dataset->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, size, size, pixels.data(), size, size, GDT_Byte, 0, 0),
            CE_None);
  GDALClose(dataset);
}

TEST_F(IngestTest, IngestsAnOrbitalImageWithItsDem) {
  WriteGeoTiff(dir_ / "ortho.tif", 1000, 2000, true);
  WriteGeoTiff(dir_ / "dem.tif", 1002, 1998, true);
  store::Store store(store_path_);
  const OrbitalIngestSummary summary = IngestOrbital(store, (dir_ / "ortho.tif").string(), (dir_ / "dem.tif").string());
  ASSERT_TRUE(summary.dem_tile_id);
  const store::TileRecord tile = store.GetTile(summary.image_tile_id);
  EXPECT_EQ(tile.kind, "image");
  EXPECT_EQ(tile.driver, "GTiff");
  EXPECT_NEAR(tile.pixel_scale_m, 0.25, 1e-12);
  EXPECT_EQ(tile.geotransform[0], 1000.0);
  EXPECT_NE(tile.crs_wkt.find("Mars"), std::string::npos);
  EXPECT_EQ(tile.dem_tile_id, summary.dem_tile_id);
  const OrbitalIngestSummary again = IngestOrbital(store, (dir_ / "ortho.tif").string(), (dir_ / "dem.tif").string());
  EXPECT_TRUE(again.image_already_stored);
  EXPECT_EQ(store.ListTiles().size(), 2u);
}

TEST_F(IngestTest, RejectsARasterWithoutGeoreferencing) {
  WriteGeoTiff(dir_ / "plain.tif", 0, 0, false);
  { store::Store create(store_path_); }
  const std::string before = rovernav::testing::StoreFingerprint(store_path_);
  store::Store store(store_path_);
  try {
    IngestOrbital(store, (dir_ / "plain.tif").string(), std::nullopt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plain.tif"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no georeferencing"), std::string::npos);
  }
  EXPECT_EQ(rovernav::testing::StoreFingerprint(store_path_), before);
}

TEST_F(IngestTest, RejectsADemThatDoesNotOverlapItsImage) {
  WriteGeoTiff(dir_ / "ortho.tif", 1000, 2000, true);
  WriteGeoTiff(dir_ / "far-dem.tif", 90000, 2000, true);
  store::Store store(store_path_);
  const std::string before = rovernav::testing::StoreFingerprint(store_path_);
  try {
    IngestOrbital(store, (dir_ / "ortho.tif").string(), (dir_ / "far-dem.tif").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("far-dem.tif"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("does not overlap"), std::string::npos);
  }
  EXPECT_EQ(rovernav::testing::StoreFingerprint(store_path_), before);
}

TEST_F(IngestTest, RejectsAFileGdalCannotOpen) {
  std::ofstream(dir_ / "junk.tif") << "junk";
  store::Store store(store_path_);
  EXPECT_THROW(IngestOrbital(store, (dir_ / "junk.tif").string(), std::nullopt), InputError);
}

TEST(RealOrbitalData, IngestsTheSharedIsis3AndGeoTiffProducts) {
  const fs::path data = ROVERNAV_SHARED_DATA;
  const fs::path isis = data / "mars-orbital" / "isis3";
  if (!fs::exists(isis)) GTEST_SKIP() << "../shared/data/mars-orbital is absent on this machine";
  store::Store store(":memory:");
  int ingested = 0;
  for (const auto& entry : fs::recursive_directory_iterator(data / "mars-orbital")) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".cub" && ext != ".tif") continue;
    IngestOrbital(store, entry.path().string(), std::nullopt);
    ++ingested;
  }
  EXPECT_GT(ingested, 2);
  for (const store::TileRecord& tile : store.ListTiles()) {
    EXPECT_GT(tile.pixel_scale_m, 0.0) << tile.path;
    std::string wkt = tile.crs_wkt;
    std::transform(wkt.begin(), wkt.end(), wkt.begin(), [](unsigned char c) { return std::tolower(c); });
    EXPECT_NE(wkt.find("mars"), std::string::npos) << tile.path;
  }
}

}  // namespace
}  // namespace rovernav::pipeline
