// rovernav ingest --format pds: the real products of ../shared/data/mars-rover, the stored models
// against the label text, stereo pairing (PDS3 and PDS4), the prior pose's frames, frame_cameras,
// migration 0019, and bad input through the binary (exit 1, one line naming the file, store
// unchanged). No real PDS4 product is at hand (../shared/data/README.md): PDS4 is synthetic here.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "io/image_decode.h"
#include "io/pds_product.h"

#include "common/test_traverse.h"
#include "core/error.h"
#include "core/file_util.h"
#include "io/synthetic_pds.h"
#include "pipeline/info.h"
#include "pipeline/ingest.h"
#include "pipeline/pds_ingest.h"
#include "store/database.h"
#include "store/migrations.h"
#include "store/store.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;
using testing::SyntheticProduct;

const fs::path kRoverData = fs::path(ROVERNAV_SHARED_DATA) / "mars-rover";

PdsIngestOptions Quiet() {
  PdsIngestOptions options;
  options.show_progress = false;
  return options;
}

// The labelled components, read from the label text by a regex of their own (not the ODL parser).
std::vector<std::vector<double>> ComponentsFromLabelText(const std::string& text) {
  std::vector<std::vector<double>> components;
  const std::size_t group = text.find("GEOMETRIC_CAMERA_MODEL");
  const std::size_t end = text.find("END_GROUP", group);
  const std::string model = text.substr(group, end - group);
  const std::regex component(R"(MODEL_COMPONENT_(\d)\s*=\s*(\([^)]*\)|[-+0-9.eE]+))");
  const std::regex number(R"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)");
  for (auto it = std::sregex_iterator(model.begin(), model.end(), component); it != std::sregex_iterator(); ++it) {
    const std::string values = (*it)[2];
    std::vector<double> v;
    for (auto n = std::sregex_iterator(values.begin(), values.end(), number); n != std::sregex_iterator(); ++n) {
      v.push_back(std::stod(n->str()));
    }
    components.push_back(v);
  }
  return components;
}

std::vector<std::vector<double>> ComponentsFromRawJson(const std::string& text) {
  const std::string list = nlohmann::json::parse(text).at("camera_model_component_list").get<std::string>();
  std::vector<std::vector<double>> components;
  const std::regex number(R"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)");
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t semicolon = list.find(';', start);
    if (semicolon == std::string::npos) semicolon = list.size();
    const std::string part = list.substr(start, semicolon - start);
    std::vector<double> v;
    for (auto n = std::sregex_iterator(part.begin(), part.end(), number); n != std::sregex_iterator(); ++n) {
      v.push_back(std::stod(n->str()));
    }
    components.push_back(v);
    start = semicolon + 1;
  }
  return components;
}

std::vector<std::vector<double>> ComponentsFromModelJson(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  std::vector<std::vector<double>> components;
  for (const char* name : {"C", "A", "H", "V", "O", "R", "E", "T", "P"}) {
    if (!j.contains(name)) continue;
    components.push_back(j.at(name).is_array() ? j.at(name).get<std::vector<double>>()
                                               : std::vector<double>{j.at(name).get<double>()});
  }
  return components;
}

int CountLabels(const fs::path& dir) {
  int n = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::string ext = entry.path().extension().string();
    n += ext == ".LBL" || ext == ".lbl" || name.ends_with("-metadata.json");
  }
  return n;
}

TEST(RealMissionProducts, EveryProductIngestsWithItsModelAsLabelled) {
  if (!fs::exists(kRoverData)) GTEST_SKIP() << "../shared/data/mars-rover is absent on this machine";
  store::Store store(":memory:");
  std::map<std::string, int> per_folder;
  std::map<std::string, int> per_type;
  for (const char* folder : {"msl-navcam-pds", "vicar-rs", "m2020-navcam-raw"}) {
    const PdsIngestSummary summary = IngestMissionProducts(store, {kRoverData / folder}, Quiet());
    EXPECT_EQ(summary.products, CountLabels(kRoverData / folder)) << folder;
    per_folder[folder] = summary.products;
    for (const auto& [type, count] : summary.products_per_model_type) per_type[type] += count;
    std::printf("%s: %d products, %d stereo and %d mono frames\n", folder, summary.products,
                summary.stereo_frames_added, summary.mono_frames_added);
  }
  for (const auto& [type, count] : per_type) std::printf("  %s: %d products\n", type.c_str(), count);
  EXPECT_EQ(per_folder["msl-navcam-pds"], 4);
  EXPECT_EQ(per_folder["vicar-rs"], 6);
  EXPECT_EQ(per_folder["m2020-navcam-raw"], 2);
  EXPECT_GT(per_type["CAHV"], 0);
  EXPECT_GT(per_type["CAHVOR"], 0);
  EXPECT_GT(per_type["CAHVORE"], 0);

  auto rows = store.db().Cached(
      "SELECT p.label_path, p.product_kind, p.label_bytes, c.model_type, c.model_json FROM frame_products p "
      "JOIN frame_cameras c ON c.frame_id = p.frame_id AND c.eye = p.eye");
  int compared = 0;
  while (rows->Step()) {
    const std::string label_path = rows->Text(0);
    SCOPED_TRACE(label_path);
    const std::string label_text = ReadFileText(label_path);
    const std::vector<std::uint8_t> stored_label = rows->Blob(2);
    EXPECT_EQ(std::string(stored_label.begin(), stored_label.end()), label_text);  // kept as it came
    const auto labelled = rows->Text(1) == "raw_json" ? ComponentsFromRawJson(label_text)
                                                      : ComponentsFromLabelText(label_text);
    const auto stored = ComponentsFromModelJson(rows->Text(4));
    const std::size_t expected_count = rows->Text(3) == "CAHV" ? 4 : rows->Text(3) == "CAHVOR" ? 6 : 9;
    ASSERT_EQ(labelled.size(), expected_count);
    ASSERT_EQ(stored.size(), labelled.size());
    for (std::size_t i = 0; i < stored.size(); ++i) {
      EXPECT_EQ(stored[i], labelled[i]) << "component " << i + 1;  // the same printed digits, the same double
    }
    ++compared;
  }
  EXPECT_EQ(compared, 12);

  // Every stored image decodes as stages read it, at the labelled size.
  auto frames = store.db().Cached("SELECT frame_id FROM frames");
  int decoded = 0;
  while (frames->Step()) {
    const store::FrameRecord frame = store.GetFrame(store::FrameId{frames->Int(0)});
    const io::DecodedImage image = io::DecodeImage(frame.left_image, frame.left_path);
    EXPECT_EQ(image.width, frame.width);
    EXPECT_EQ(image.height, frame.height);
    ++decoded;
  }
  EXPECT_EQ(decoded, 12);  // every real product is a single eye: 12 mono frames
  // Each labels its start time (START_TIME; the raw JSON's date_taken_utc).
  auto times = store.db().Cached("SELECT count(*) FROM frame_products WHERE start_time GLOB '20[0-9][0-9]-[01][0-9]-*T*'");
  ASSERT_TRUE(times->Step());
  EXPECT_EQ(times->Int(0), 12);
}

TEST(RealMissionProducts, ThePriorPoseIsTheLabelledRoverPoseInTheProjectSiteFrame) {
  const fs::path label =
      kRoverData / "msl-navcam-pds/pds/images/MSLNAV_0XXX/DATA/SOL01343/NLB_516721703EDR_F0540992CCAM15900M1.LBL";
  if (!fs::exists(label)) GTEST_SKIP() << "../shared/data/mars-rover is absent on this machine";
  store::Store store(":memory:");
  IngestMissionProducts(store, {label}, Quiet());
  const std::vector<store::FrameInfo> frames = store.ListFrames(store.ResolveTraverse("pds-msl").id);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_TRUE(frames[0].T_site_body_prior);
  // ORIGIN_OFFSET_VECTOR = (9.57832,-9.24059,-0.301764) north, east, down: east, north, up.
  EXPECT_TRUE(frames[0].T_site_body_prior->translation().isApprox(Eigen::Vector3d(-9.24059, 9.57832, 0.301764)));
  EXPECT_EQ(frames[0].sol, 1343);
  EXPECT_DOUBLE_EQ(frames[0].timestamp_s, 516721703.665);
  auto row = store.db().Cached("SELECT instrument, eye, sclk, site_index, drive_index, start_time FROM frame_products");
  ASSERT_TRUE(row->Step());
  EXPECT_EQ(row->Text(0), "NAV_LEFT_B");
  EXPECT_EQ(row->Text(1), "left");
  EXPECT_EQ(row->Text(2), "516721703.665");
  EXPECT_EQ(row->Int(3), 54);
  EXPECT_EQ(row->Int(4), 992);
  EXPECT_EQ(row->Text(5), "2016-05-17T02:09:14.164");
}

TEST(MissionPose, SiteBodyFromMissionRoverPoseTurnsNorthEastDownIntoEastNorthUp) {
  io::LabelledRoverPose pose;
  pose.origin_offset_m = {1.5, -2.25, 0.125};
  // 90 degrees about the site's down axis: the rover faces east.
  pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Rigid3d T_site_body = *SiteBodyFromMissionRoverPose(pose);
  EXPECT_TRUE(T_site_body.translation().isApprox(Eigen::Vector3d(-2.25, 1.5, -0.125)));
  EXPECT_TRUE((T_site_body.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX()));  // forward: east
  EXPECT_TRUE((T_site_body.linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitY()));  // left: north
  EXPECT_TRUE((T_site_body.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ()));  // up: up
  pose.rotation.reset();
  EXPECT_FALSE(SiteBodyFromMissionRoverPose(pose));
}

// Migration 0019 rebuilds frame_products to take 'pds4' and start_time; the rows stay.
TEST(MissionProductsMigration, RebuildingFrameProductsKeepsItsRowsAndTakesPds4) {
  store::Database db(":memory:", store::OpenMode::kReadWrite);
  std::vector<store::Migration> before;
  for (const store::Migration& m : store::BuiltinMigrations()) {
    if (m.version < 19) before.push_back(m);
  }
  store::Migrate(db, before);
  db.Exec("PRAGMA foreign_keys = OFF");  // a product row without its frame: the rebuild copies what is there
  const std::string insert =
      "INSERT INTO frame_products (frame_id, eye, mission, instrument, camera, product_id, product_kind, label_path, "
      "image_path, label_bytes, sclk, sclk_s, sol, site_index, model_type, model_json, rover_qw, width, height) "
      "VALUES (7, '%s', 'MSL', 'NAV_LEFT_B', 'NAV_B', 'P', '%s', '/l', '/i', x'0102', '1.5', 1.5, 12, 54, 'CAHV', "
      "'{\"C\":[1,2,3]}', 0.5, 4, 3)";
  auto sql = [&](const char* eye, const char* kind) {
    char buffer[512];
    std::snprintf(buffer, sizeof buffer, insert.c_str(), eye, kind);
    return std::string(buffer);
  };
  db.Exec(sql("left", "pds3"));
  EXPECT_THROW(db.Exec(sql("right", "pds4")), StoreError);  // 0015's CHECK
  store::Migrate(db);
  EXPECT_GE(store::SchemaVersion(db), 19);
  auto row = db.Cached(
      "SELECT frame_id, eye, product_kind, label_bytes, sclk, site_index, model_json, rover_qw, width, start_time IS NULL "
      "FROM frame_products");
  ASSERT_TRUE(row->Step());
  EXPECT_EQ(row->Int(0), 7);
  EXPECT_EQ(row->Text(1), "left");
  EXPECT_EQ(row->Text(2), "pds3");
  EXPECT_EQ(row->Blob(3), (std::vector<std::uint8_t>{1, 2}));
  EXPECT_EQ(row->Text(4), "1.5");
  EXPECT_EQ(row->Int(5), 54);
  EXPECT_EQ(row->Text(6), "{\"C\":[1,2,3]}");
  EXPECT_EQ(row->Double(7), 0.5);
  EXPECT_EQ(row->Int(8), 4);
  EXPECT_EQ(row->Int(9), 1);
  EXPECT_FALSE(row->Step());
  row->Reset();
  db.Exec(sql("right", "pds4"));
  EXPECT_THROW(db.Exec(sql("mono", "pds5")), StoreError);
  auto cameras = db.Cached("SELECT count(*) FROM frame_cameras WHERE frame_id = 7");
  ASSERT_TRUE(cameras->Step());
  EXPECT_EQ(cameras->Int(0), 2);  // the view reads the new table
  auto index = db.Cached("SELECT count(*) FROM sqlite_master WHERE type = 'index' AND name = 'frame_products_by_sclk'");
  ASSERT_TRUE(index->Step());
  EXPECT_EQ(index->Int(0), 1);
}

class PdsIngestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeScratchDir(std::string("pds-ingest-") +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
    store_ = (dir_ / "store.sqlite").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A stereo pair of one SCLK second and a lone right exposure, in `products/`.
  fs::path WriteProducts() {
    const fs::path products = dir_ / "products";
    fs::create_directories(products);
    SyntheticProduct left;
    left.sclk = "600000000.100";
    testing::WriteSyntheticPds3(products / "NLB_600000000.IMG", left);
    SyntheticProduct right = left;
    right.instrument = "NAV_RIGHT_B";
    right.frame_id = "RIGHT";
    right.sclk = "600000000.350";
    right.seed = 2;
    testing::WriteSyntheticDetached(products / "NRB_600000000.LBL", products / "NRB_600000000.IMG", right);
    SyntheticProduct lone = right;
    lone.sclk = "600000100.000";
    lone.seed = 3;
    testing::WriteSyntheticPds3(products / "NRB_600000100.IMG", lone);
    std::ofstream(products / "README.txt") << "not a product";
    return products;
  }

  testing::CommandResult Run(const std::string& args) {
    return testing::RunCommand(std::string(ROVERNAV_BINARY) + " --store '" + store_ + "' " + args);
  }

  fs::path dir_;
  std::string store_;
};

TEST_F(PdsIngestTest, PairsLeftAndRightOfOneSclkAndKeepsASingleEyeMono) {
  const fs::path products = WriteProducts();
  store::Store store(store_);
  const PdsIngestSummary summary = IngestMissionProducts(store, {products}, Quiet());
  EXPECT_EQ(summary.products, 3);
  EXPECT_EQ(summary.stereo_frames_added, 1);
  EXPECT_EQ(summary.mono_frames_added, 1);
  ASSERT_EQ(summary.notices.size(), 1u);  // README.txt
  EXPECT_NE(summary.notices[0].find("README.txt"), std::string::npos);
  const store::TraverseRecord traverse = store.ResolveTraverse("pds-msl");
  const std::vector<store::FrameInfo> frames = store.ListFrames(traverse.id);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_FALSE(frames[0].right_sha256.empty());
  EXPECT_TRUE(frames[1].right_sha256.empty());  // mono
  const store::FrameRecord stereo = store.GetFrame(frames[0].id);
  EXPECT_EQ(stereo.left_image, ReadFileBytes(products / "NLB_600000000.IMG"));   // as it came
  EXPECT_EQ(stereo.right_image, ReadFileBytes(products / "NRB_600000000.IMG"));  // the detached label's data file
  EXPECT_EQ(stereo.bit_depth, 16);

  auto cameras = store.db().Cached("SELECT frame_id, eye, instrument, model_type FROM frame_cameras ORDER BY frame_id, eye");
  std::vector<std::string> rows;
  while (cameras->Step()) rows.push_back(cameras->Text(1) + " " + cameras->Text(2) + " " + cameras->Text(3));
  EXPECT_EQ(rows, (std::vector<std::string>{"left NAV_LEFT_B CAHVOR", "right NAV_RIGHT_B CAHVOR",
                                            "right NAV_RIGHT_B CAHVOR"}));

  // Again: nothing added, nothing changed.
  const std::string before = testing::StoreFingerprint(store_);
  const PdsIngestSummary again = IngestMissionProducts(store, {products}, Quiet());
  EXPECT_EQ(again.frames_already_stored, 2);
  EXPECT_EQ(again.stereo_frames_added + again.mono_frames_added, 0);
  EXPECT_EQ(testing::StoreFingerprint(store_), before);
}

// PDS4 products as Mars 2020 ships them (a .xml beside an .IMG with its own ODL header), plus a
// lone left exposure whose data file has no header of its own, and XML that is no product label.
TEST_F(PdsIngestTest, APds4PairOfOneSclkIsOneStereoFrameAndASingleEyeAMonoFrame) {
  const fs::path products = dir_ / "m2020";
  fs::create_directories(products);
  SyntheticProduct left;
  left.mission = "M2020";
  left.instrument = "NAVCAM_LEFT";
  left.sclk = "722782785.631";
  left.sol = 629;
  left.site = 30;
  left.drive = 1344;
  left.width = 40;
  left.height = 24;
  testing::WriteSyntheticPds4WithOdlHeader(products / "NLF_0722782785.xml", products / "NLF_0722782785.IMG", left);
  SyntheticProduct right = left;
  right.instrument = "NAVCAM_RIGHT";
  right.frame_id = "RIGHT";
  right.sclk = "722782785.902";
  right.seed = 2;
  testing::WriteSyntheticPds4WithOdlHeader(products / "NRF_0722782785.xml", products / "NRF_0722782785.IMG", right);
  SyntheticProduct lone = left;
  lone.sclk = "722782900.000";
  lone.seed = 3;
  testing::WriteSyntheticPds4(products / "NLF_0722782900.xml", products / "NLF_0722782900.VIC", lone, 128);
  std::ofstream(products / "bundle.xml") << "<?xml version=\"1.0\"?>\n<Product_Bundle xmlns=\"http://pds.nasa.gov/pds4/pds/v1\"/>\n";
  std::ofstream(products / "notes.xml") << "<notes>not a label</notes>\n";

  EXPECT_EQ(FindMissionProducts({products / "NLF_0722782900.xml"}, nullptr),
            std::vector<fs::path>{products / "NLF_0722782900.xml"});  // named explicitly
  store::Store store(store_);
  const PdsIngestSummary summary = IngestMissionProducts(store, {products}, Quiet());
  EXPECT_EQ(summary.products, 3);  // the .IMG files are read through their labels, not again
  EXPECT_EQ(summary.stereo_frames_added, 1);
  EXPECT_EQ(summary.mono_frames_added, 1);
  ASSERT_EQ(summary.notices.size(), 2u) << ::testing::PrintToString(summary.notices);
  EXPECT_NE(summary.notices[0].find("bundle.xml: skipped, not a PDS4 Product_Observational label"), std::string::npos);
  EXPECT_NE(summary.notices[1].find("notes.xml: skipped"), std::string::npos);

  const std::vector<store::FrameInfo> frames = store.ListFrames(store.ResolveTraverse("pds-m2020").id);
  ASSERT_EQ(frames.size(), 2u);
  const store::FrameRecord stereo = store.GetFrame(frames[0].id);
  EXPECT_EQ(stereo.left_image, ReadFileBytes(products / "NLF_0722782785.IMG"));  // as it came
  EXPECT_EQ(stereo.right_image, ReadFileBytes(products / "NRF_0722782785.IMG"));
  EXPECT_DOUBLE_EQ(stereo.timestamp_s, 722782785.631);
  EXPECT_EQ(stereo.sol, 629);
  EXPECT_EQ(io::DecodeImage(stereo.left_image, "left").width, 40);  // through the data file's own header
  ASSERT_TRUE(stereo.T_site_body_prior);
  // Vector_Origin_Offset (1.5, -2.25, 0.125) north, east, down: east, north, up.
  EXPECT_TRUE(stereo.T_site_body_prior->translation().isApprox(Eigen::Vector3d(-2.25, 1.5, -0.125)));
  const store::FrameRecord mono = store.GetFrame(frames[1].id);
  EXPECT_TRUE(mono.right_image.empty());
  EXPECT_EQ(mono.left_image, ReadFileBytes(products / "NLF_0722782900.VIC"));

  auto rows = store.db().Cached(
      "SELECT eye, product_kind, label_path, label_bytes, model_json, start_time, site_index, drive_index, "
      "image_offset_bytes, rover_reference_index, model_reference_index FROM frame_products ORDER BY frame_id, eye");
  const std::string expected_model = io::ReadMissionProduct(products / "NLF_0722782785.IMG").model.ToJson();
  std::vector<std::string> eyes;
  while (rows->Step()) {
    SCOPED_TRACE(rows->Text(2));
    eyes.push_back(rows->Text(0));
    EXPECT_EQ(rows->Text(1), "pds4");
    EXPECT_EQ(fs::path(rows->Text(2)).extension(), ".xml");
    const std::vector<std::uint8_t> label = rows->Blob(3);
    EXPECT_EQ(std::string(label.begin(), label.end()), ReadFileText(rows->Text(2)));  // kept as it came
    EXPECT_EQ(rows->Text(4), expected_model);  // as labelled, as the PDS3 header of the same file has it
    EXPECT_EQ(rows->Text(5), "2022-11-27T01:08:36.002Z");
    EXPECT_EQ(rows->Int(6), 30);
    EXPECT_EQ(rows->Int(7), 1344);
    EXPECT_EQ(rows->Int(9), 30);
    EXPECT_EQ(rows->Text(10), "(30,1344,1)");
  }
  EXPECT_EQ(eyes, (std::vector<std::string>{"left", "right", "left"}));

  const std::string before = testing::StoreFingerprint(store_);
  EXPECT_EQ(IngestMissionProducts(store, {products}, Quiet()).frames_already_stored, 2);
  EXPECT_EQ(testing::StoreFingerprint(store_), before);
}

TEST_F(PdsIngestTest, ManifestFramesArePinholeInFrameCamerasAndInfoCountsCameras) {
  const fs::path traverse_dir = dir_ / "traverse";
  testing::TestTraverseOptions options;
  options.frames = 3;
  testing::WriteTestTraverse(traverse_dir, options);
  store::Store store(store_);
  IngestOptions ingest;
  ingest.show_progress = false;
  IngestTraverse(store, traverse_dir, ingest);
  IngestMissionProducts(store, {WriteProducts()}, Quiet());
  auto pinhole = store.db().Cached(
      "SELECT count(*), min(json_extract(model_json, '$.fx')) FROM frame_cameras WHERE model_type = 'pinhole'");
  ASSERT_TRUE(pinhole->Step());
  EXPECT_EQ(pinhole->Int(0), 6);  // 3 frames, 2 eyes
  EXPECT_GT(pinhole->Double(1), 0.0);
  const std::string info = FormatStoreSummary(SummarizeStore(store));
  EXPECT_NE(info.find("camera NAV_RIGHT_B (CAHVOR): 2 frames"), std::string::npos) << info;
  EXPECT_NE(info.find("camera NAV_LEFT_B (CAHVOR): 1 frames"), std::string::npos) << info;
  EXPECT_NE(info.find("(pinhole): 3 frames"), std::string::npos) << info;
}

TEST_F(PdsIngestTest, StereoStagesSkipMonoFramesWithOneNotice) {
  const fs::path products = dir_ / "mono";
  fs::create_directories(products);
  SyntheticProduct p;
  testing::WriteSyntheticPds3(products / "a.IMG", p);
  p.sclk = "500000100.0";
  testing::WriteSyntheticPds3(products / "b.IMG", p);
  ASSERT_EQ(Run("ingest --format pds '" + products.string() + "'").exit_code, 0);
  for (const std::string stage : {"vo", "map", "hazard"}) {
    const testing::CommandResult result = Run(stage + " --rig NAV_B");
    SCOPED_TRACE(stage + ": " + result.out + result.err);
    EXPECT_NE(result.err.find(stage + ": rig NAV_B: skipped 2 mono frame(s)"), std::string::npos);
    EXPECT_EQ(result.err.find("terminate"), std::string::npos);  // no crash
    EXPECT_LE(result.exit_code, 1);
  }
}

// Product pairs that share one left and one right model run on their linearized pair: the right
// eye's C is the left's moved 0.424 m along the left model's H' (about -x of the rover frame).
// When the models differ between frames, or both eyes share one centre, the frames are skipped.
TEST_F(PdsIngestTest, StereoStagesRunProductPairsOfOneModelPairAndSkipTheOthers) {
  auto write_pair = [&](const fs::path& products, const std::string& sclk, const std::string& right_c) {
    fs::create_directories(products);
    SyntheticProduct left;
    left.sclk = sclk;
    left.width = 96;
    left.height = 96;
    testing::WriteSyntheticPds3(products / ("L_" + sclk + ".IMG"), left);
    SyntheticProduct right = left;
    right.instrument = "NAV_RIGHT_B";
    right.frame_id = "RIGHT";
    right.seed = 2;
    right.model_c = right_c;
    testing::WriteSyntheticPds3(products / ("R_" + sclk + ".IMG"), right);
  };
  const std::string baseline_c = "(0.59424,0.66198,-1.84592)";
  write_pair(dir_ / "one", "600000000.1", baseline_c);
  write_pair(dir_ / "one", "600000010.1", baseline_c);
  ASSERT_EQ(Run("ingest --format pds '" + (dir_ / "one").string() + "'").exit_code, 0);
  for (const std::string stage : {"vo", "map --pose prior", "hazard --pose prior"}) {
    const testing::CommandResult result = Run(stage + " --rig NAV_B");
    SCOPED_TRACE(stage + ": " + result.out + result.err);
    EXPECT_NE(result.err.find("rig NAV_B: 2 product frame(s) on their CAHVOR pair, linearized and rectified"),
              std::string::npos);
    EXPECT_EQ(result.exit_code, 0);
  }
  store::Store store(store_, store::OpenMode::kReadOnly);
  auto vo_rows = store.db().Cached("SELECT count(*) FROM vo_frames");
  ASSERT_TRUE(vo_rows->Step());
  EXPECT_EQ(vo_rows->Int(0), 2) << "vo ran on both product frames";

  // A third pair with its right eye 10 cm further: two model pairs in one rig.
  write_pair(dir_ / "two", "600000020.1", "(0.49424,0.66198,-1.84592)");
  ASSERT_EQ(Run("ingest --format pds '" + (dir_ / "two").string() + "'").exit_code, 0);
  const testing::CommandResult differing = Run("vo --rig NAV_B --restart");
  EXPECT_NE(differing.err.find("skipped 0 mono frame(s) and 3 stereo product frame(s): their camera models differ "
                               "between frames"),
            std::string::npos)
      << differing.err;

  // Both eyes at one centre do not linearize.
  write_pair(dir_ / "same", "600000030.1", "");
  ASSERT_EQ(Run("ingest --format pds --traverse same '" + (dir_ / "same").string() + "'").exit_code, 0);
  const testing::CommandResult same = Run("vo --traverse same --rig NAV_B");
  EXPECT_NE(same.err.find("their camera models do not linearize"), std::string::npos) << same.err;
}

// Bad input through the binary: exit 1, one line naming the file and the problem, store unchanged.
class PdsBadInputTest : public PdsIngestTest {
 protected:
  // `named`: the file the message must name, when not the one given.
  void ExpectRefused(const fs::path& bad, const std::string& problem, fs::path named = {}) {
    if (named.empty()) named = bad;
    const fs::path good = dir_ / "good";
    fs::create_directories(good);
    SyntheticProduct p;
    p.sclk = "700000000.0";
    testing::WriteSyntheticPds3(good / "g.IMG", p);
    ASSERT_EQ(Run("ingest --format pds '" + good.string() + "'").exit_code, 0);
    const std::string before = testing::StoreFingerprint(store_);
    // The bad product comes after a good new one: the good one must not be stored either.
    SyntheticProduct other = p;
    other.sclk = "700000500.0";
    testing::WriteSyntheticPds3(dir_ / "new_good.IMG", other);
    const testing::CommandResult result =
        Run("ingest --format pds '" + (dir_ / "new_good.IMG").string() + "' '" + bad.string() + "'");
    EXPECT_EQ(result.exit_code, 1) << result.out << result.err;
    EXPECT_NE(result.err.find(named.string() + ": "), std::string::npos) << result.err;
    EXPECT_NE(result.err.find(problem), std::string::npos) << result.err;
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
    EXPECT_EQ(testing::StoreFingerprint(store_), before);
  }
};

TEST_F(PdsBadInputTest, ALabelThatDoesNotParse) {
  const fs::path bad = dir_ / "bad.LBL";
  std::ofstream(bad) << "PDS_VERSION_ID = PDS3\r\nINSTRUMENT_ID = \"NAV_LEFT_B\r\nEND\r\n";
  ExpectRefused(bad, "label does not parse");
}

TEST_F(PdsBadInputTest, APointerPastTheEndOfTheFile) {
  const fs::path bad = dir_ / "past.IMG";
  testing::WriteSyntheticPds3(bad, SyntheticProduct{});
  fs::resize_file(bad, io::ReadMissionProduct(bad).layout->offset_bytes);  // the label's records only
  ExpectRefused(bad, "image pointer is past the end of the file");
}

TEST_F(PdsBadInputTest, ATruncatedImageOfARealProduct) {
  const fs::path real = kRoverData / "vicar-rs/mer/mer2/navcam/1n579700548ffld2fcp1981l0m1.img";
  if (!fs::exists(real)) GTEST_SKIP() << "../shared/data/mars-rover is absent on this machine";
  const fs::path bad = dir_ / "1n579700548ffld2fcp1981l0m1.img";
  fs::copy_file(real, bad);
  fs::copy_file(real.string() + ".lbl", bad.string() + ".lbl");
  fs::resize_file(bad, fs::file_size(bad) - 1000);
  ExpectRefused(bad.string() + ".lbl", "image is truncated", bad);
}

TEST_F(PdsBadInputTest, AModelWithTheWrongNumberOfComponents) {
  SyntheticProduct p;
  p.model_type = "CAHVORE";
  p.model_components = 7;
  testing::WriteSyntheticPds3(dir_ / "cahvore7.IMG", p);
  ExpectRefused(dir_ / "cahvore7.IMG", "CAHVORE camera model has 7 components, expected 9");
}

TEST_F(PdsBadInputTest, AnUnknownInstrument) {
  SyntheticProduct p;
  p.instrument = "SUPERCAM_RMI";
  testing::WriteSyntheticPds3(dir_ / "rmi.IMG", p);
  ExpectRefused(dir_ / "rmi.IMG", "unknown instrument 'SUPERCAM_RMI'");
}

// PDS4 labels through the binary: the same one-line refusals.
SyntheticProduct M2020Left() {
  SyntheticProduct p;
  p.mission = "M2020";
  p.instrument = "NAVCAM_LEFT";
  p.sclk = "722782785.631";
  return p;
}

TEST_F(PdsBadInputTest, APds4LabelThatDoesNotParse) {
  const fs::path bad = dir_ / "bad.xml";
  std::ofstream(bad) << "<?xml version=\"1.0\"?>\n<Product_Observational xmlns=\"http://pds.nasa.gov/pds4/pds/v1\">\n"
                        "<Identification_Area>\n</Product_Observational>\n";
  ExpectRefused(bad, "XML label does not parse");
}

TEST_F(PdsBadInputTest, APds4ArrayPastTheEndOfItsDataFile) {
  testing::WriteSyntheticPds4(dir_ / "past.xml", dir_ / "past.IMG", M2020Left(), 512);
  fs::resize_file(dir_ / "past.IMG", 100);
  ExpectRefused(dir_ / "past.xml", "image pointer is past the end of the file", dir_ / "past.IMG");
}

TEST_F(PdsBadInputTest, ATruncatedPds4Image) {
  testing::WriteSyntheticPds4(dir_ / "cut.xml", dir_ / "cut.IMG", M2020Left(), 512);
  fs::resize_file(dir_ / "cut.IMG", fs::file_size(dir_ / "cut.IMG") - 2);
  ExpectRefused(dir_ / "cut.xml", "image is truncated", dir_ / "cut.IMG");
}

TEST_F(PdsBadInputTest, APds4ModelWithTheWrongNumberOfComponents) {
  SyntheticProduct p = M2020Left();
  p.model_type = "CAHVORE";
  p.model_components = 7;
  testing::WriteSyntheticPds4(dir_ / "cahvore7.xml", dir_ / "cahvore7.IMG", p);
  ExpectRefused(dir_ / "cahvore7.xml", "CAHVORE camera model has 7 components, expected 9");
}

TEST_F(PdsBadInputTest, APds4UnknownInstrument) {
  SyntheticProduct p = M2020Left();
  p.instrument = "SUPERCAM_RMI";
  testing::WriteSyntheticPds4(dir_ / "rmi.xml", dir_ / "rmi.IMG", p);
  ExpectRefused(dir_ / "rmi.xml", "unknown instrument 'SUPERCAM_RMI'");
}

TEST_F(PdsBadInputTest, APds4LabelWithoutItsDataFile) {
  testing::WriteSyntheticPds4(dir_ / "lost.xml", dir_ / "lost.IMG", M2020Left());
  fs::remove(dir_ / "lost.IMG");
  ExpectRefused(dir_ / "lost.xml", "the image file lost.IMG is missing");
}

}  // namespace
}  // namespace rovernav::pipeline
