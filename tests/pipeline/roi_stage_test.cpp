// rovernav roi / eval roi over a simulated tiny scene: orbital tile and traverse.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/test_traverse.h"
#include "tiny_scene_fixture.h"
#include "core/error.h"
#include "pipeline/ingest.h"
#include "pipeline/evaluate.h"
#include "pipeline/roi_model.h"
#include "pipeline/roi_stage.h"
#include "eval/sim_truth.h"
#include "store/query.h"
#include "store/localize_table.h"
#include "store/roi_table.h"
#include "store/stage_run_table.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

class RoiStageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("roi-stage"));
    scene_ = new fs::path(rovernav::testing::TinyScene(*dir_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
  }
  void SetUp() override {
    store_ = std::make_unique<store::Store>(":memory:");
    const auto s = IngestOrbital(*store_, (*scene_ / "orbital" / "ortho.tif").string(),
                                 (*scene_ / "orbital" / "dem.tif").string());
    tile_ = s.image_tile_id.value;
    orbital_.tile_id = tile_;
  }
  int Count(const std::string& table) {
    auto s = store_->db().Cached("SELECT COUNT(*) FROM " + table);
    s->Step();
    return static_cast<int>(s->Int(0));
  }
  // truth/rocks.csv with the given rocks, plus one of at_every_roi_m (if > 0) at every stored
  // ROI's centroid.
  void WriteRocks(const fs::path& truth, const std::vector<rovernav::eval::TruthRock>& rocks, double at_every_roi_m) {
    std::ofstream csv(truth / "rocks.csv");
    csv.precision(12);
    csv << "x_m,y_m,z_top_m,lat_deg,lon_deg,diameter_m,visible\n";
    for (const rovernav::eval::TruthRock& r : rocks)
      csv << r.x_m << "," << r.y_m << "," << r.z_top_m << "," << r.lat_deg << "," << r.lon_deg << "," << r.diameter_m << ",1\n";
    if (at_every_roi_m > 0)
      for (const auto& roi : store::ListOrbitalRois(*store_, store::TileId{tile_}))
        csv << "0,0,0," << roi.lat_deg << "," << roi.lon_deg << "," << at_every_roi_m << ",1\n";
  }
  // Rover ROIs on the tiny scene's NavCam, trained on its labels, with the paper's landmarks.
  RoverRoiRunOptions NavcamRoverOptions() const {
    RoverRoiRunOptions o;
    o.rig = "navcam";
    o.show_progress = false;
    o.pose_source = PoseSource::kTruth;
    o.model.train_from = scene_->string();
    o.detector.saliency.grid_cols = 16;
    o.min_depth_m = 3.0;  // 128 px images: SGBM loses the leftmost num_disparities columns
    o.min_spacing_m = 0;  // every frame of the 2 m scene, and one landmark per ROI (the paper's)
    o.whole_rocks = false;
    return o;
  }
  static fs::path* dir_;    // this suite's scratch space
  static fs::path* scene_;  // read only: shared by test processes
  std::unique_ptr<store::Store> store_;
  std::int64_t tile_ = 0;
  OrbitalRoiRunOptions orbital_;
};
fs::path* RoiStageTest::dir_ = nullptr;
fs::path* RoiStageTest::scene_ = nullptr;

TEST_F(RoiStageTest, TrainsDetectsStoresAndEvaluatesAnOrbitalTile) {
  orbital_.model.train_from = scene_->string();
  const OrbitalRoiRunSummary s = RunOrbitalRoi(*store_, orbital_);
  EXPECT_EQ(s.model.origin, "trained");
  EXPECT_GT(s.model.model_id, 0);
  EXPECT_GT(s.rois, 0);
  EXPECT_EQ(s.per_class[0] + s.per_class[1] + s.per_class[2], s.rois);
  const auto model = store::FindRoiModel(*store_, "orbital", "default");
  ASSERT_TRUE(model);
  const nlohmann::json provenance = nlohmann::json::parse(model->provenance);
  EXPECT_EQ(provenance["source"], "simulator");
  EXPECT_EQ(provenance["preset"], "tiny");
  EXPECT_EQ(provenance["split_blobs_m"].get<double>(), 1.25);  // the default: large blobs split
  EXPECT_GE(model->loo_accuracy, 0.0);
  EXPECT_LE(model->loo_accuracy, 1.0);
  // The shadow shift measured on the training tile moves rock ROIs towards the sun (south-east
  // here: east of and south of their centroids) by less than their size; other classes stay.
  ASSERT_TRUE(provenance["shadow_shift"].is_object()) << model->provenance;
  EXPECT_GT(provenance["shadow_shift"]["rocks"].get<int>(), 0);
  ASSERT_TRUE(std::isfinite(s.shadow_shift_per_diameter));
  EXPECT_DOUBLE_EQ(s.shadow_shift_per_diameter, provenance["shadow_shift"]["along_per_diameter"].get<double>());
  EXPECT_EQ(provenance["sun_azimuth_deg"].get<double>(), 135.0);
  const auto rois = store::ListOrbitalRois(*store_, store::TileId{tile_});
  ASSERT_EQ(static_cast<int>(rois.size()), s.rois);
  int corrected = 0;
  for (const auto& r : rois) {
    EXPECT_EQ(r.ground_lat_deg.has_value(), r.roi_class == "rock");
    if (r.ground_lat_deg) {
      ++corrected;
      ASSERT_TRUE(r.ground_lon_deg && r.shadow_shift_m);
      EXPECT_NEAR(*r.shadow_shift_m, std::abs(s.shadow_shift_per_diameter) * r.size_m, 1e-6);
      EXPECT_LT(*r.shadow_shift_m, r.size_m);
      if (s.shadow_shift_per_diameter > 0) {
        EXPECT_LT(*r.ground_lat_deg, r.lat_deg);  // south
        EXPECT_GT(*r.ground_lon_deg, r.lon_deg);  // east
      }
    }
  }
  EXPECT_EQ(corrected, s.per_class[1]);
  for (const auto& r : rois) {
    EXPECT_EQ(r.model_id, model->model_id);
    EXPECT_GE(r.size_m, 0.5);  // the 0.5 m x 0.5 m minimum blob
    EXPECT_TRUE(r.elevation_m.has_value());
    EXPECT_GE(r.polygon_px.size(), 2u);
    EXPECT_NEAR(r.lat_deg, rois.front().lat_deg, 0.01);  // a few tens of metres apart at most
    EXPECT_GT(r.class_score, 0.0);
  }
  // A second run without --restart keeps what is stored.
  orbital_.model.train_from.clear();
  EXPECT_TRUE(RunOrbitalRoi(*store_, orbital_).already_done);
  // An overlay asked of stored ROIs is drawn from them: the same picture a fresh detection draws.
  {
    OrbitalRoiRunOptions drawn = orbital_;
    drawn.overlay_png = (*dir_ / "stored_rois.png").string();
    const OrbitalRoiRunSummary from_store = RunOrbitalRoi(*store_, drawn);
    EXPECT_TRUE(from_store.already_done);
    EXPECT_TRUE(from_store.overlay_written);
    // The tile's image moved away since ingest: a clear error, no picture, and the store as it was.
    {
      const std::string image_path = store_->GetTile(store::TileId{tile_}).path;
      const std::string before = rovernav::testing::StoreFingerprint(store_->db().path());
      fs::rename(image_path, image_path + ".moved");
      OrbitalRoiRunOptions missing = drawn;
      missing.overlay_png = (*dir_ / "missing_image.png").string();
      EXPECT_THROW(RunOrbitalRoi(*store_, missing), InputError);
      fs::rename(image_path + ".moved", image_path);
      EXPECT_FALSE(fs::exists(missing.overlay_png));
      EXPECT_EQ(rovernav::testing::StoreFingerprint(store_->db().path()), before);
    }
    drawn.restart = true;
    drawn.overlay_png = (*dir_ / "fresh_rois.png").string();
    EXPECT_TRUE(RunOrbitalRoi(*store_, drawn).overlay_written);
    auto bytes = [](const fs::path& p) {
      std::ifstream in(p, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    };
    const std::string stored_png = bytes(*dir_ / "stored_rois.png");
    EXPECT_GT(stored_png.size(), 100u);
    EXPECT_EQ(stored_png, bytes(*dir_ / "fresh_rois.png"));
  }
  // orbital.shadow_correction false: every ROI stands at its centroid.
  {
    OrbitalRoiRunOptions plain = orbital_;
    plain.restart = true;
    plain.shadow_correction = false;
    const OrbitalRoiRunSummary p = RunOrbitalRoi(*store_, plain);
    EXPECT_FALSE(std::isfinite(p.shadow_shift_per_diameter));
    for (const auto& r : store::ListOrbitalRois(*store_, store::TileId{tile_})) {
      EXPECT_FALSE(r.ground_lat_deg || r.ground_lon_deg || r.shadow_shift_m);
    }
  }

  rovernav::eval::RoiEvalOptions eval;
  eval.truth_dir = (*scene_ / "truth").string();
  const rovernav::eval::RoiEvaluation e = EvaluateRoi(*store_, eval);
  EXPECT_TRUE(e.has_orbital);
  EXPECT_EQ(e.orbital_rois, s.rois);
  int total = 0;
  for (const auto& row : e.orbital_confusion)
    for (int v : row) total += v;
  for (int v : e.orbital_small_rock_rois) total += v;
  EXPECT_EQ(total, s.rois) << "every ROI is in the confusion or a don't-care";
  int by_diameter = 0;
  for (const rovernav::eval::RecallBin& b : e.orbital_rock_recall_by_diameter) by_diameter += b.truth;
  EXPECT_EQ(by_diameter, e.truth_rocks);
  for (double v : {e.orbital_rock_recall, e.orbital_rock_precision, e.orbital_ground_rejected}) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_DOUBLE_EQ(e.loo_accuracy_orbital, model->loo_accuracy);
}

// A rock from a pixel up to the 0.5 m limit under a ground ROI makes it a don't-care: out of the
// confusion, ground_rejected and the precisions, in the *_strict figures as a false detection.
TEST_F(RoiStageTest, RocksBelowTheSizeLimitAreDontCares) {
  orbital_.model.train_from = scene_->string();
  RunOrbitalRoi(*store_, orbital_);
  const store::TileRecord tile = store_->GetTile(store::TileId{tile_});
  ASSERT_LT(tile.pixel_scale_m, 0.5);
  const fs::path truth = *dir_ / "dont-care-truth";
  fs::remove_all(truth);
  fs::copy(*scene_ / "truth", truth, fs::copy_options::recursive);
  // Only the rocks of 0.5 m and more: no don't-care at all.
  std::vector<rovernav::eval::TruthRock> rocks = rovernav::eval::ReadTruthRocks(truth / "rocks.csv");
  std::erase_if(rocks, [](const rovernav::eval::TruthRock& r) { return r.diameter_m < 0.5; });
  // small_diameter_m > 0: one small rock at every ROI's centroid.
  auto write_rocks = [&](double small_diameter_m) { WriteRocks(truth, rocks, small_diameter_m); };
  rovernav::eval::RoiEvalOptions eval;
  eval.truth_dir = truth.string();
  write_rocks(0);
  const rovernav::eval::RoiEvaluation none = EvaluateRoi(*store_, eval);
  EXPECT_EQ(none.orbital_small_rock_rois, (std::array<int, 3>{0, 0, 0}));
  EXPECT_DOUBLE_EQ(none.orbital_rock_precision, none.orbital_rock_precision_strict);
  EXPECT_DOUBLE_EQ(none.orbital_ground_rejected, none.orbital_ground_rejected_strict);
  const auto& ground = none.orbital_confusion[0];
  ASSERT_GT(ground[0] + ground[1] + ground[2], 0) << "the tiny tile needs false detections for this test";

  // Below a pixel: no blob of its own, so no don't-care.
  write_rocks(0.5 * tile.pixel_scale_m);
  EXPECT_EQ(EvaluateRoi(*store_, eval).orbital_small_rock_rois, (std::array<int, 3>{0, 0, 0}));

  // Between a pixel and 0.5 m under every ROI: every false detection becomes a don't-care.
  write_rocks(0.5 * (tile.pixel_scale_m + 0.5));
  const rovernav::eval::RoiEvaluation small = EvaluateRoi(*store_, eval);
  EXPECT_EQ(small.orbital_small_rock_rois, ground);
  EXPECT_EQ(small.false_detections, 0);
  EXPECT_EQ(small.orbital_confusion[1], none.orbital_confusion[1]);
  EXPECT_EQ(small.orbital_confusion[2], none.orbital_confusion[2]);
  EXPECT_DOUBLE_EQ(small.orbital_rock_precision_strict, none.orbital_rock_precision);
  EXPECT_DOUBLE_EQ(small.orbital_ground_rejected_strict, none.orbital_ground_rejected);
  const rovernav::eval::Confusion& c = small.orbital_confusion;
  EXPECT_DOUBLE_EQ(small.orbital_rock_precision, static_cast<double>(c[1][1]) / std::max(1, c[1][1] + c[2][1]));
  EXPECT_EQ(small.truth_rocks, none.truth_rocks) << "the small rocks are not asked for";
}

// A ROI that finds a rock of the size limit (the recall's rule, RockMatcher) is a rock detection
// whatever its label coverage: recall and precision judge a ROI alike.
TEST_F(RoiStageTest, RoisThatFindARockAreRockDetections) {
  orbital_.model.train_from = scene_->string();
  RunOrbitalRoi(*store_, orbital_);
  const fs::path truth = *dir_ / "big-rock-truth";
  fs::remove_all(truth);
  fs::copy(*scene_ / "truth", truth, fs::copy_options::recursive);
  // A rock of diameter_m at every ROI's centroid, 0: none.
  auto write_rocks = [&](double diameter_m) { WriteRocks(truth, {}, diameter_m); };
  rovernav::eval::RoiEvalOptions eval;
  eval.truth_dir = truth.string();
  write_rocks(0);
  const rovernav::eval::RoiEvaluation bare = EvaluateRoi(*store_, eval);
  const auto& ground = bare.orbital_confusion[0];
  ASSERT_GT(ground[0] + ground[1] + ground[2], 0) << "the tiny tile needs false detections for this test";
  EXPECT_DOUBLE_EQ(bare.orbital_rock_precision, bare.orbital_rock_precision_by_coverage) << "no rock to find";
  EXPECT_DOUBLE_EQ(bare.orbital_ground_rejected, bare.orbital_ground_rejected_by_coverage);
  // A 10 m rock at every ROI's centroid: every box is short enough to find one.
  write_rocks(10.0);
  const rovernav::eval::RoiEvaluation rocks = EvaluateRoi(*store_, eval);
  EXPECT_EQ(rocks.orbital_confusion[0], (std::array<int, 3>{0, 0, 0}));
  EXPECT_EQ(rocks.orbital_confusion[2], (std::array<int, 3>{0, 0, 0}));
  EXPECT_EQ(rocks.false_detections, 0);
  const rovernav::eval::Confusion& c = bare.orbital_confusion;
  ASSERT_GT(c[0][1] + c[1][1] + c[2][1], 0) << "some ROI is classified rock";
  EXPECT_DOUBLE_EQ(rocks.orbital_rock_precision, 1.0);
  EXPECT_GT(rocks.orbital_rock_recall, 0.0);
  // The label-coverage figures do not depend on the rocks of the size limit.
  EXPECT_DOUBLE_EQ(rocks.orbital_rock_precision_by_coverage, bare.orbital_rock_precision_by_coverage);
  EXPECT_DOUBLE_EQ(rocks.orbital_ground_rejected_by_coverage, bare.orbital_ground_rejected_by_coverage);
  // With a don't-care rock (0.3 m) under every ROI too, the coverage figures keep that rule's
  // don't-cares out even where a ROI now finds a 10 m rock.
  const store::TileRecord tile = store_->GetTile(store::TileId{tile_});
  ASSERT_LT(tile.pixel_scale_m, 0.3);
  std::vector<rovernav::eval::TruthRock> small;
  for (const auto& roi : store::ListOrbitalRois(*store_, store::TileId{tile_})) {
    rovernav::eval::TruthRock r;
    r.lat_deg = roi.lat_deg;
    r.lon_deg = roi.lon_deg;
    r.diameter_m = 0.3;
    small.push_back(r);
  }
  WriteRocks(truth, small, 0);
  const rovernav::eval::RoiEvaluation small_only = EvaluateRoi(*store_, eval);
  WriteRocks(truth, small, 10.0);
  const rovernav::eval::RoiEvaluation small_and_big = EvaluateRoi(*store_, eval);
  EXPECT_DOUBLE_EQ(small_and_big.orbital_rock_precision_by_coverage, small_only.orbital_rock_precision_by_coverage);
  EXPECT_DOUBLE_EQ(small_and_big.orbital_ground_rejected_by_coverage, small_only.orbital_ground_rejected_by_coverage);
}

// Training with the don't-cares left out drops only ground blobs over small rocks.
TEST_F(RoiStageTest, TrainingCanLeaveOutBlobsOverSmallRocks) {
  auto provenance_of = [&](const std::string& name, double skip_below_m) {
    OrbitalRoiRunOptions o = orbital_;
    o.model.name = name;
    o.model.train_from = scene_->string();
    o.restart = true;
    o.train_skip_small_rocks_below_m = skip_below_m;
    RunOrbitalRoi(*store_, o);
    return nlohmann::json::parse(store::FindRoiModel(*store_, "orbital", name)->provenance);
  };
  const nlohmann::json all = provenance_of("all", 0), skip = provenance_of("skip", 0.5);
  EXPECT_EQ(all["skipped_small_rock_blobs"], 0);
  const int skipped = skip["skipped_small_rock_blobs"].get<int>();
  EXPECT_GT(skipped, 0) << "the tiny tile has ground blobs over rocks of 0.25-0.5 m";
  EXPECT_EQ(skip["detected_per_class"]["ground"].get<int>() + skipped, all["detected_per_class"]["ground"].get<int>());
  EXPECT_EQ(skip["detected_per_class"]["rock"], all["detected_per_class"]["rock"]);
  EXPECT_EQ(skip["detected_per_class"]["outcrop"], all["detected_per_class"]["outcrop"]);
  OrbitalRoiRunOptions bad = orbital_;
  bad.model.name = "bad";
  bad.model.train_from = scene_->string();
  bad.train_skip_small_rocks_below_m = -1;
  const int rois = Count("orbital_rois");
  EXPECT_THROW(RunOrbitalRoi(*store_, bad), InputError);
  EXPECT_FALSE(store::FindRoiModel(*store_, "orbital", "bad"));
  EXPECT_EQ(Count("orbital_rois"), rois);
}

TEST_F(RoiStageTest, ReusesAModelFromAnotherStore) {
  const fs::path other_path = *dir_ / "other.sqlite";
  fs::remove(other_path);
  {
    store::Store other(other_path.string());
    const auto s = IngestOrbital(other, (*scene_ / "orbital" / "ortho.tif").string(), std::nullopt);
    OrbitalRoiRunOptions o;
    o.tile_id = s.image_tile_id.value;
    o.model.name = "shared";
    o.model.train_from = scene_->string();
    RunOrbitalRoi(other, o);
  }
  orbital_.model.name = "shared";
  orbital_.model.model_store = other_path.string();
  const OrbitalRoiRunSummary s = RunOrbitalRoi(*store_, orbital_);
  EXPECT_EQ(s.model.origin, "copied");
  const auto model = store::FindRoiModel(*store_, "orbital", "shared");
  ASSERT_TRUE(model);
  EXPECT_NE(model->provenance.find("copied_from"), std::string::npos);
  // Copying again finds the same model already here.
  orbital_.restart = true;
  EXPECT_EQ(RunOrbitalRoi(*store_, orbital_).model.origin, "stored");
}

// Shipped models (issue 26 item 6): on a store without a model the run takes the model rovernav
// ships for its side, stores it under "default" (later runs find it stored), and classifies with it.
TEST_F(RoiStageTest, AFreshStoreUsesTheShippedModels) {
  for (const char* side : {"orbital", "rover"}) {
    const std::optional<store::RoiModelRecord> shipped = ShippedRoiModel(side);
    ASSERT_TRUE(shipped) << "datasets/models/" << side << ".json (scripts/make-models)";
    const nlohmann::json provenance = nlohmann::json::parse(shipped->provenance);
    EXPECT_EQ(provenance["made_by"]["script"], "scripts/make-models") << side;
    EXPECT_EQ(provenance["source"], "simulator") << side;
    // The file form round-trips the record: the same model bytes.
    const store::RoiModelRecord again = RoiModelFromFileJson(RoiModelFileJson(*shipped), "test");
    EXPECT_EQ(again.model, shipped->model) << side;
    EXPECT_EQ(again.provenance, shipped->provenance) << side;
  }
  const OrbitalRoiRunSummary s = RunOrbitalRoi(*store_, orbital_);
  EXPECT_EQ(s.model.origin, "shipped");
  EXPECT_GT(s.model.model_id, 0);
  EXPECT_EQ(s.model.training_samples,
            static_cast<int>(RoiModelFileJson(*ShippedRoiModel("orbital"))["model"]["labels"].size()));
  EXPECT_GT(s.rois, 0);
  EXPECT_GT(s.per_class[1], 0) << "the tiny tile's rocks";
  EXPECT_EQ(s.per_class[0] + s.per_class[1] + s.per_class[2], s.rois);
  EXPECT_TRUE(std::isfinite(s.shadow_shift_per_diameter)) << "the shipped model's shadow shift is read";
  // The tile's sun from its image's metadata (the simulator writes it), not the training tiles'.
  const store::TileRecord tile = store_->GetTile(store::TileId{tile_});
  ASSERT_TRUE(tile.sun_azimuth_deg && tile.sun_elevation_deg);
  EXPECT_DOUBLE_EQ(*tile.sun_azimuth_deg, 135.0);
  EXPECT_DOUBLE_EQ(s.shading_azimuth_deg, 135.0);
  EXPECT_EQ(s.sun_source, "tile metadata");
  const auto stored = store::FindRoiModel(*store_, "orbital", "default");
  ASSERT_TRUE(stored);
  EXPECT_NE(stored->provenance.find("\"shipped\":\"datasets/models/orbital.json\""), std::string::npos) << stored->provenance;
  orbital_.restart = true;
  EXPECT_EQ(RunOrbitalRoi(*store_, orbital_).model.origin, "stored");

  IngestOptions ingest;
  ingest.show_progress = false;
  IngestTraverse(*store_, *scene_ / "traverse", ingest);
  RoverRoiRunOptions rover;
  rover.show_progress = false;
  rover.pose_source = PoseSource::kTruth;
  const RoverRoiRunSummary r = RunRoverRoi(*store_, rover);
  EXPECT_EQ(r.model.origin, "shipped");
  EXPECT_GT(r.rois, 0);
  // Another name is not the default: it must be trained or copied.
  orbital_.model.name = "mine";
  EXPECT_THROW(RunOrbitalRoi(*store_, orbital_), InputError);
}

TEST(RoiModelFileTest, AFileThatIsNotAModelIsRefusedNamingIt) {
  const auto expect_error = [](const char* json, const std::string& message) {
    try {
      RoiModelFromFileJson(nlohmann::json::parse(json), "m.json");
      ADD_FAILURE() << json;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"format": "other"})", "m.json: not a rovernav ROI model file");
  expect_error(R"({"format": "rovernav-roi-model/1", "side": "orbital"})", "m.json: ");
  expect_error(R"({"format": "rovernav-roi-model/1", "side": "sky", "name": "n", "feature_set": "blob", "k": 3,
                   "loo_accuracy": 1, "provenance": {}, "model": {}})",
               "m.json: side must be orbital or rover");
  expect_error(R"({"format": "rovernav-roi-model/1", "side": "rover", "name": "n", "feature_set": "blob", "k": 3,
                   "loo_accuracy": 1, "provenance": {}, "model": {"format": "x"}})",
               "m.json: not a rovernav ROI model");
}

// train_also_from (more --train-from folders): the extra folder's blobs join the training set (the same folder twice gives
// twice the blobs of each class before the per-class subsample) and are named in the provenance.
TEST_F(RoiStageTest, TrainingPoolsMoreSimulatorFolders) {
  orbital_.model.train_from = scene_->string();
  orbital_.train.max_per_class = 100000;  // no subsample: the counts show the pooling
  orbital_.model.name = "single";
  RunOrbitalRoi(*store_, orbital_);
  orbital_.model.name = "pooled";
  orbital_.train_also_from = {scene_->string()};
  orbital_.restart = true;
  RunOrbitalRoi(*store_, orbital_);
  const nlohmann::json single = nlohmann::json::parse(store::FindRoiModel(*store_, "orbital", "single")->provenance);
  const nlohmann::json pooled = nlohmann::json::parse(store::FindRoiModel(*store_, "orbital", "pooled")->provenance);
  EXPECT_TRUE(single["also_from"].empty());
  ASSERT_EQ(pooled["also_from"].size(), 1u);
  EXPECT_EQ(pooled["also_from"][0]["preset"], "tiny");
  EXPECT_EQ(pooled["also_from"][0]["detected_per_class"], single["detected_per_class"]);
  int single_total = 0;
  for (const char* c : {"ground", "rock", "outcrop"}) {
    EXPECT_EQ(pooled["samples_per_class"][c].get<int>(), 2 * single["samples_per_class"][c].get<int>()) << c;
    single_total += single["samples_per_class"][c].get<int>();
  }
  EXPECT_GT(single_total, 0);
}

// Provenance (issue 26): the tile's ROIs are kept only under the configuration that made them.
TEST_F(RoiStageTest, TheTilesRoisAreNotKeptUnderAnotherConfiguration) {
  orbital_.model.train_from = scene_->string();
  RunOrbitalRoi(*store_, orbital_);
  orbital_.model.train_from.clear();
  EXPECT_TRUE(RunOrbitalRoi(*store_, orbital_).already_done) << "the same configuration";
  OrbitalRoiRunOptions other = orbital_;
  other.detector.hessian_n_sigma = 1.5;
  const std::string before = rovernav::testing::StoreFingerprint(store_->db().path());
  try {
    RunOrbitalRoi(*store_, other);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("roi of tile " + std::to_string(tile_) +
                                         " was stored under another configuration"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("first differing key: orbital.detector.hessian_n_sigma, stored 2.0, now 1.5"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(rovernav::testing::StoreFingerprint(store_->db().path()), before);
  other.restart = true;
  EXPECT_FALSE(RunOrbitalRoi(*store_, other).already_done);
  const auto runs = store::ListStageRuns(*store_);
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& run : runs) {
    EXPECT_EQ(run.stage, "roi_orbital");
    EXPECT_EQ(run.tile_id, tile_);
    EXPECT_FALSE(run.traverse_id.has_value());
  }
  EXPECT_EQ(nlohmann::json::parse(runs[1].config_json)["orbital"]["detector"]["hessian_n_sigma"], 1.5);
}

// A stored model run with detector settings other than its training's says which ones differ.
TEST_F(RoiStageTest, ReportsDetectorSettingsThatDifferFromTheModelsTraining) {
  orbital_.model.train_from = scene_->string();
  orbital_.detector.split_blob_side_m = 1.25;
  const OrbitalRoiRunSummary trained = RunOrbitalRoi(*store_, orbital_);
  EXPECT_TRUE(trained.detector_mismatches.empty());
  const nlohmann::json provenance = nlohmann::json::parse(store::FindRoiModel(*store_, "orbital", orbital_.model.name)->provenance);
  EXPECT_DOUBLE_EQ(provenance["split_blobs_m"].get<double>(), 1.25);
  EXPECT_DOUBLE_EQ(provenance["hessian_n_sigma"].get<double>(), orbital_.detector.hessian_n_sigma);
  orbital_.model.train_from.clear();  // the stored model from now on
  orbital_.restart = true;
  EXPECT_TRUE(RunOrbitalRoi(*store_, orbital_).detector_mismatches.empty()) << "same settings";
  orbital_.detector.split_blob_side_m = 0;
  orbital_.detector.hessian_n_sigma = 1.5;
  const std::vector<std::string> differ = RunOrbitalRoi(*store_, orbital_).detector_mismatches;
  ASSERT_EQ(differ.size(), 2u);
  EXPECT_EQ(differ[0], "split_blobs_m 0 (the model was trained with 1.25)");
  EXPECT_EQ(differ[1].rfind("hessian_n_sigma 1.5 (", 0), 0u) << differ[1];
}

TEST_F(RoiStageTest, TheRockVoteShareTravelsWithTheModel) {
  orbital_.model.train_from = scene_->string();
  orbital_.min_rock_vote_share = 0.7;
  const OrbitalRoiRunSummary trained = RunOrbitalRoi(*store_, orbital_);
  EXPECT_DOUBLE_EQ(trained.rock_vote_share, 0.7);
  EXPECT_EQ(trained.rock_vote_share_source, "given");
  const nlohmann::json provenance = nlohmann::json::parse(store::FindRoiModel(*store_, "orbital", orbital_.model.name)->provenance);
  EXPECT_DOUBLE_EQ(provenance["rock_vote_share"].get<double>(), 0.7);
  // The stored model, no share given: the recorded one, and the same classes as the training run.
  orbital_.model.train_from.clear();
  orbital_.restart = true;
  orbital_.min_rock_vote_share = std::nan("");
  const OrbitalRoiRunSummary reused = RunOrbitalRoi(*store_, orbital_);
  EXPECT_DOUBLE_EQ(reused.rock_vote_share, 0.7);
  EXPECT_EQ(reused.rock_vote_share_source, "model");
  EXPECT_EQ(reused.per_class[1], trained.per_class[1]);
  // Given: it wins; the majority calls at least as many rocks as a share of 0.7.
  orbital_.min_rock_vote_share = 0;
  const OrbitalRoiRunSummary majority = RunOrbitalRoi(*store_, orbital_);
  EXPECT_EQ(majority.rock_vote_share_source, "given");
  EXPECT_GE(majority.per_class[1], trained.per_class[1]);
  // A model trained without a share records the default operating point, 0.6, and runs with it.
  store::Store other(":memory:");
  const auto ingested = IngestOrbital(other, (*scene_ / "orbital" / "ortho.tif").string(),
                                      (*scene_ / "orbital" / "dem.tif").string());
  OrbitalRoiRunOptions plain;
  plain.tile_id = ingested.image_tile_id.value;
  plain.model.train_from = scene_->string();
  const OrbitalRoiRunSummary p = RunOrbitalRoi(other, plain);
  EXPECT_EQ(p.rock_vote_share_source, "model");
  EXPECT_DOUBLE_EQ(p.rock_vote_share, 0.6);
  EXPECT_LE(p.per_class[1], majority.per_class[1]);
}

TEST_F(RoiStageTest, PooledTrainingNeedsTrainFromAndSimulatorFolders) {
  const int models = Count("roi_models");
  OrbitalRoiRunOptions o = orbital_;
  o.train_also_from = {scene_->string()};
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);  // no --train-from
  o.model.train_from = scene_->string();
  o.train_also_from = {(*dir_ / "nowhere").string()};
  try {
    RunOrbitalRoi(*store_, o);
    ADD_FAILURE() << "a missing folder was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Count("roi_models"), models);
}

TEST_F(RoiStageTest, BadInputLeavesTheStoreUntouched) {
  const int models = Count("roi_models"), rois = Count("orbital_rois");
  OrbitalRoiRunOptions o = orbital_;
  o.model.name = "mine";
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);  // no model of that name stored, none to train or ship
  o = orbital_;
  o.tile_id = 999;
  o.model.train_from = scene_->string();
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);  // no such tile
  o = orbital_;
  o.model.train_from = (*dir_ / "nowhere").string();
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);  // not a simulator folder
  o.model.train_from = scene_->string();
  o.model.model_store = (*dir_ / "x.sqlite").string();
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);  // both sources
  o = orbital_;
  o.model.model_store = (*dir_ / "missing.sqlite").string();
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);
  o = orbital_;
  o.detector.entropy_window_px = 4;
  o.model.train_from = scene_->string();
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);  // bad option
  EXPECT_EQ(Count("roi_models"), models);
  EXPECT_EQ(Count("orbital_rois"), rois);
  // A DEM tile is not an image.
  o = orbital_;
  o.model.train_from = scene_->string();
  o.tile_id = store_->GetTile(store::TileId{tile_}).dem_tile_id.value().value;
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);
  // Training twice under one name.
  o = orbital_;
  o.model.train_from = scene_->string();
  RunOrbitalRoi(*store_, o);
  o.restart = true;
  EXPECT_THROW(RunOrbitalRoi(*store_, o), InputError);
  rovernav::eval::RoiEvalOptions eval;
  eval.truth_dir = (*dir_ / "nowhere").string();
  EXPECT_THROW(EvaluateRoi(*store_, eval), InputError);
}

// The one rig rule (issue 26 item 5): with no rig named, the traverse's primary rig; results of
// two rigs live side by side, so a re-run on one keeps the other's landmarks and localization runs.
TEST_F(RoiStageTest, LandmarksOfTwoRigsLiveSideBySide) {
  IngestOptions ingest;
  ingest.show_progress = false;
  IngestTraverse(*store_, *scene_ / "traverse", ingest);
  const auto traverse = store_->ResolveTraverse("");
  EXPECT_EQ(traverse.primary_rig, "locam") << "the manifest names none: its first rig";
  EXPECT_EQ(store_->ResolveRig(traverse, "").rig.name, "locam");
  const store::RigId navcam = store_->ResolveRig(traverse, "navcam").id;
  const store::RigId locam = store_->ResolveRig(traverse, "locam").id;

  RoverRoiRunOptions o = NavcamRoverOptions();
  const RoverRoiRunSummary on_navcam = RunRoverRoi(*store_, o);
  ASSERT_GT(on_navcam.landmarks, 0);
  const auto navcam_landmarks = store::ListLandmarks(*store_, traverse.id, navcam);
  EXPECT_EQ(static_cast<int>(navcam_landmarks.size()), on_navcam.landmarks);
  {
    store::LocalizationRunRecord run;
    run.traverse_id = traverse.id;
    run.rig_id = navcam;
    run.tile_id = store::TileId{tile_};
    run.decision = "not_localized";
    run.reason = "test";
    run.options_json = run.inputs_json = run.evidence_json = "{}";
    store::LandmarkPositionRecord position;
    position.landmark_id = navcam_landmarks.front().landmark_id;
    store::InsertLandmarkPosition(*store_, store::InsertLocalizationRun(*store_, run), position);
  }

  o.rig.clear();  // the primary rig
  o.model.train_from.clear();
  o.restart = true;
  const RoverRoiRunSummary on_locam = RunRoverRoi(*store_, o);
  EXPECT_EQ(on_locam.localization_runs_dropped, 0) << "the navcam run used navcam landmarks";
  EXPECT_EQ(Count("localization_runs"), 1);
  EXPECT_EQ(static_cast<int>(store::ListLandmarks(*store_, traverse.id, navcam).size()), on_navcam.landmarks);
  EXPECT_EQ(static_cast<int>(store::ListLandmarks(*store_, traverse.id, locam).size()), on_locam.landmarks);
  EXPECT_EQ(static_cast<int>(store::ListLandmarks(*store_, traverse.id).size()), on_navcam.landmarks + on_locam.landmarks);

  // A navcam re-run replaces the navcam landmarks and drops the run that used them, not locam's.
  o.rig = "navcam";
  const RoverRoiRunSummary again = RunRoverRoi(*store_, o);
  EXPECT_EQ(again.localization_runs_dropped, 1);
  EXPECT_EQ(static_cast<int>(store::ListLandmarks(*store_, traverse.id, locam).size()), on_locam.landmarks);
  EXPECT_EQ(static_cast<int>(store::ListLandmarks(*store_, traverse.id, navcam).size()), again.landmarks);

  // A store made before schema 0017 records no primary rig: the traverse's first rig with frames.
  store_->db().Exec("UPDATE traverses SET primary_rig = NULL");
  EXPECT_EQ(store_->ResolveRig(store_->ResolveTraverse(""), "").id, locam);
}

TEST_F(RoiStageTest, RoverRoisAndLandmarksAlongATraverse) {
  IngestOptions ingest;
  ingest.show_progress = false;
  IngestTraverse(*store_, *scene_ / "traverse", ingest);
  RoverRoiRunOptions o = NavcamRoverOptions();
  const RoverRoiRunSummary s = RunRoverRoi(*store_, o);
  EXPECT_GT(s.frames, 0);
  EXPECT_EQ(s.pose_source, "truth");
  EXPECT_EQ(s.model.k, 5);  // 4.2
  EXPECT_EQ(s.model.feature_set, "grey+entropy+gabor");
  const auto traverse = store_->ResolveTraverse("");
  const auto landmarks = store::ListLandmarks(*store_, traverse.id);
  EXPECT_EQ(static_cast<int>(landmarks.size()), s.landmarks);
  for (const auto& l : landmarks) {
    EXPECT_EQ(l.pose_source, "truth");
    EXPECT_EQ(l.covariance.size(), 9u);
    EXPECT_GT(l.covariance[0], 0.0);
    EXPECT_GE(l.n_obs, 1);
    EXPECT_LE(l.first_frame_id.value, l.last_frame_id.value);
    EXPECT_NE(l.roi_class, "ground");
  }
  EXPECT_EQ(Count("rover_rois"), s.rois);
  // Every stored landmark was seen in 3 frames or more (the automatic minimum, every frame processed).
  EXPECT_EQ(s.min_observations_used, 3);
  {
    auto q = store_->db().Cached(
        "SELECT COUNT(DISTINCT frame_id) FROM rover_rois WHERE landmark_id IS NOT NULL GROUP BY landmark_id");
    while (q->Step()) EXPECT_GE(q->Int(0), 3);
  }
  o.restart = true;
  o.model.train_from.clear();
  // min_observations 1 (the paper): the same merging, and the unconfirmed landmarks are stored too.
  o.min_observations = 1;
  const RoverRoiRunSummary every = RunRoverRoi(*store_, o);
  EXPECT_EQ(every.rois, s.rois);
  EXPECT_EQ(every.landmarks_unconfirmed, 0);
  EXPECT_EQ(every.landmarks, s.landmarks + s.landmarks_unconfirmed);
  EXPECT_GT(s.landmarks_unconfirmed, 0);  // the tiny scene has single sightings
  EXPECT_EQ(Count("landmarks"), every.landmarks);
  o.min_observations = -1;
  EXPECT_THROW(RunRoverRoi(*store_, o), InputError);
  EXPECT_EQ(Count("landmarks"), every.landmarks);
  o.min_observations = 0;
  // rover.icp: every frame after the first is refined or keeps its increment; the same detections.
  o.icp = true;
  const RoverRoiRunSummary icp = RunRoverRoi(*store_, o);
  EXPECT_EQ(icp.icp_refined + icp.icp_failed, icp.frames - 1);
  EXPECT_EQ(icp.rois, s.rois);
  o.icp_step_px = 0;
  EXPECT_THROW(RunRoverRoi(*store_, o), InputError);
  o.icp_step_px = 4;
  o.icp_options.plane_sigma_m = 0;
  EXPECT_THROW(RunRoverRoi(*store_, o), InputError);
  EXPECT_EQ(Count("rover_rois"), icp.rois);
  o.icp_options = IcpOptions{};
  o.icp = false;
  // rover.min_spacing_m: a spacing longer than the traverse keeps the first frame only.
  o.min_spacing_m = 1e6;
  const RoverRoiRunSummary first_only = RunRoverRoi(*store_, o);
  EXPECT_EQ(first_only.min_observations_used, 1);  // sparse frames: no confirmation asked
  EXPECT_EQ(first_only.frames, 1);
  EXPECT_EQ(first_only.frames_skipped, s.frames - 1);
  EXPECT_EQ(Count("rover_rois"), first_only.rois);
  const int kept = Count("rover_rois");
  o.min_spacing_m = -1;
  EXPECT_THROW(RunRoverRoi(*store_, o), InputError);
  EXPECT_EQ(Count("rover_rois"), kept);
  o.min_spacing_m = 0;
  // Whole rocks: the same detections; some rock ROI takes its stereo cluster's larger extent.
  const auto rock_sizes = [&] {
    std::vector<double> sizes;
    auto q = store_->db().Cached("SELECT size_m FROM rover_rois WHERE class = 'rock' AND size_m IS NOT NULL ORDER BY frame_id, box_y_px, box_x_px, box_w_px");
    while (q->Step()) sizes.push_back(q->Double(0));
    return sizes;
  };
  const RoverRoiRunSummary fragments = RunRoverRoi(*store_, o);
  const std::vector<double> fragment_sizes = rock_sizes();
  o.whole_rocks = true;
  const RoverRoiRunSummary whole = RunRoverRoi(*store_, o);
  const std::vector<double> whole_sizes = rock_sizes();
  EXPECT_EQ(whole.rois, fragments.rois);
  ASSERT_EQ(whole_sizes.size(), fragment_sizes.size());
  int grown = 0;
  for (std::size_t i = 0; i < whole_sizes.size(); ++i) {
    EXPECT_GE(whole_sizes[i], fragment_sizes[i] - 1e-9);
    grown += whole_sizes[i] > fragment_sizes[i] + 1e-6;
  }
  EXPECT_GT(grown, 0);
  // The overlay: a run that finds the landmarks stored draws the stored boxes on the first frame.
  o.overlay_png = (*dir_ / "rover_rois.png").string();
  o.restart = false;
  const RoverRoiRunSummary stored = RunRoverRoi(*store_, o);
  EXPECT_TRUE(stored.already_done);
  EXPECT_TRUE(stored.overlay_written);
  EXPECT_EQ(stored.rois, Count("rover_rois"));  // what is stored, read back
  EXPECT_EQ(stored.per_class[0] + stored.per_class[1] + stored.per_class[2], stored.rois);
  EXPECT_EQ(stored.pose_source, "truth");
  const cv::Mat drawn = cv::imread(o.overlay_png, cv::IMREAD_COLOR);
  ASSERT_FALSE(drawn.empty());
  {
    std::vector<store::RoverRoiRecord> first_rois;  // of the first frame with ROIs
    for (const auto& f : store_->ListFrames(traverse.id, store_->ResolveRig(traverse, o.rig).id)) {
      first_rois = store::ListRoverRois(*store_, f.id);
      if (!first_rois.empty()) break;
    }
    ASSERT_FALSE(first_rois.empty());
    // The overlay is a figure larger than the frame, with rock outlines in the palette's
    // vermillion (RGB 213, 94, 0) wherever the frame has rock ROIs.
    int rocks = 0;
    for (const auto& r : first_rois) rocks += r.roi_class == "rock";
    EXPECT_GT(rocks, 0);
    EXPECT_GE(drawn.cols, 900);
    int vermillion = 0;
    for (int y = 0; y < drawn.rows; ++y)
      for (int x = 0; x < drawn.cols; ++x) {
        const cv::Vec3b p = drawn.at<cv::Vec3b>(y, x);
        vermillion += p[0] < 40 && std::abs(p[1] - 94) < 30 && p[2] > 180;
      }
    EXPECT_GT(vermillion, 50);
  }
  o.restart = true;
  EXPECT_TRUE(RunRoverRoi(*store_, o).overlay_written);
  o.overlay_png.clear();
  o.whole_rocks = false;
  // --restart after a localization run that used the landmarks: the run goes with them (it used
  // to fail on the foreign keys).
  {
    store::LocalizationRunRecord run;
    run.traverse_id = traverse.id;
    run.rig_id = store_->ResolveRig(traverse, "navcam").id;
    run.tile_id = store::TileId{tile_};
    run.decision = "not_localized";
    run.reason = "test";
    run.options_json = run.inputs_json = run.evidence_json = "{}";
    const std::int64_t run_id = store::InsertLocalizationRun(*store_, run);
    store::LandmarkPositionRecord position;
    ASSERT_FALSE(store::ListLandmarks(*store_, traverse.id).empty());
    position.landmark_id = store::ListLandmarks(*store_, traverse.id).front().landmark_id;
    store::InsertLandmarkPosition(*store_, run_id, position);
  }
  const RoverRoiRunSummary after_localization = RunRoverRoi(*store_, o);
  EXPECT_EQ(after_localization.localization_runs_dropped, 1);
  EXPECT_EQ(Count("localization_runs"), 0);
  EXPECT_EQ(Count("landmark_positions"), 0);
  EXPECT_EQ(Count("rover_rois"), after_localization.rois);
  // Bad rig: InputError, nothing written.
  const int before = Count("rover_rois");
  o.rig = "nocam";
  o.model.train_from.clear();
  o.restart = true;
  EXPECT_THROW(RunRoverRoi(*store_, o), InputError);
  EXPECT_EQ(Count("rover_rois"), before);
  rovernav::eval::RoiEvalOptions eval;
  eval.truth_dir = (*scene_ / "truth").string();
  const rovernav::eval::RoiEvaluation e = EvaluateRoi(*store_, eval);
  EXPECT_TRUE(e.has_rover);
  EXPECT_GE(e.rover_rock_recall, 0.0);
  EXPECT_LE(e.rover_rock_recall, 1.0);
}

}  // namespace
}  // namespace rovernav::pipeline
