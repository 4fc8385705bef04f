// rovernav roi / eval roi through the binary: a tiny simulated scene, the JSON keys of the issue,
// and bad input -> exit 1 with the store unchanged.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/rock_masks.h"
#include "common/shared_scene.h"
#include "common/test_traverse.h"

namespace {

namespace fs = std::filesystem;
using rovernav::testing::RunCommand;
const std::string kBinary = ROVERNAV_BINARY;

class RoiCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("roi-cli"));
    // ctest's shared scene (tests/CMakeLists.txt), or the same command into scratch by hand.
    const auto scene = rovernav::testing::SharedSceneOrSimulateWith(kBinary, "tiny_seed3", *dir_ / "scene");
    scene_ = new fs::path(scene.dir);
    ASSERT_EQ(scene.simulation.exit_code, 0);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
  }
  rovernav::testing::CommandResult Run(const std::string& args) {
    return RunCommand(kBinary + " --store '" + (*dir_ / "s.sqlite").string() + "' " + args);
  }
  static fs::path* dir_;    // this suite's scratch space
  static fs::path* scene_;  // read only: shared by test processes
};
fs::path* RoiCliTest::dir_ = nullptr;
fs::path* RoiCliTest::scene_ = nullptr;

TEST_F(RoiCliTest, OrbitalRunEvalJsonAndErrors) {
  const std::string scene = scene_->string();
  ASSERT_EQ(Run("ingest-orbital '" + scene + "/orbital/ortho.tif' --dem '" + scene + "/orbital/dem.tif'").exit_code, 0);
  const std::string before = rovernav::testing::StoreFingerprint((*dir_ / "s.sqlite").string());
  // Bad input: exit 1, one line naming the problem, store unchanged.
  auto expect_error = [&](const std::string& args, const std::string& names) {
    const auto result = Run(args);
    EXPECT_EQ(result.exit_code, 1) << args;
    EXPECT_NE(result.err.find(names), std::string::npos) << result.err;
  };
  expect_error("roi --tile 2 --model mine", "--train-from");  // not stored, and only 'default' is shipped
  EXPECT_EQ(Run("roi --tile 77 --train-from '" + scene + "'").exit_code, 1);
  EXPECT_EQ(Run("roi --tile 2 --train-from '" + scene + "/nothing'").exit_code, 1);
  EXPECT_EQ(Run("roi").exit_code, 2) << "neither --tile nor --traverse: bad usage";
  EXPECT_EQ(Run("roi --tile 2 --traverse x").exit_code, 2) << "both: bad usage";
  // Former tuning flags are configuration keys (--config FILE.json): bad values name the file and the key.
  auto config = [&](const std::string& name, const std::string& json) {
    const fs::path path = *dir_ / (name + ".json");
    std::ofstream(path) << json;
    return "--config '" + path.string() + "'";
  };
  expect_error("roi --tile 2 --train-from '" + scene + "' " + config("skip", R"({"orbital": {"train_skip_small_rocks_below_m": -1}})"),
               "skip.json: orbital.train_skip_small_rocks_below_m: -1 is outside >= 0");
  expect_error("roi --traverse x --train-from '" + scene + "' --train-from '" + scene + "'", "--train-from");  // orbital pools only
  expect_error("roi --tile 2 --train-from '" + scene + "' " + config("split", R"({"orbital": {"detector": {"split_blob_side_m": -1}}})"),
               "orbital.detector.split_blob_side_m");
  expect_error("roi --tile 2 --train-from '" + scene + "' " + config("side", R"({"orbital": {"detector": {"min_blob_side_m": -0.5}}})"),
               "orbital.detector.min_blob_side_m");
  expect_error("roi --tile 2 --train-from '" + scene + "' " +
                   config("core", R"({"orbital": {"detector": {"split_blob_side_m": 1.25, "split_core_max_sigma_px": 0}}})"),
               "orbital.detector.split_core_max_sigma_px");
  expect_error("roi --tile 2 --train-from '" + scene + "' " +
                   config("nocore", R"({"orbital": {"detector": {"split_blob_side_m": 1.25, "split_core_max_sigma_px": 0.5}}})"),
               "no core");
  expect_error("roi --tile 2 --train-from '" + scene + "' " + config("vote", R"({"orbital": {"min_rock_vote_share": 1.5}})"),
               "vote.json: orbital.min_rock_vote_share: 1.5 is outside [0, 1]");
  expect_error("roi --traverse x " + config("rover_vote", R"({"rover": {"min_rock_vote_share": 0.7}})"),
               "rover_vote.json: rover.min_rock_vote_share: unknown key");  // orbital only
  expect_error("roi --tile 2 --train-from '" + scene + "' " + config("nan", R"({"orbital": {"min_rock_vote_share": "nan"}})"),
               "orbital.min_rock_vote_share: expected a number or null");
  EXPECT_EQ(Run("roi --tile 2 --traverse x").exit_code, 2);  // exclusive options: usage
  EXPECT_EQ(Run("eval roi --truth '" + scene + "/truth'").exit_code, 1);  // nothing to evaluate yet
  EXPECT_EQ(rovernav::testing::StoreFingerprint((*dir_ / "s.sqlite").string()), before);

  auto r = Run("roi --tile 2 --train-from '" + scene + "' --overlay '" + (*dir_ / "overlay.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(*dir_ / "overlay.png"));
  EXPECT_NE(r.out.find("rock vote share: 0.6 (recorded with the model)"), std::string::npos) << r.out;
  r = Run("eval roi --json --truth '" + scene + "/truth'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"orbital.rock.recall", "orbital.rock.precision", "orbital.outcrop.recall",
                          "orbital.outcrop.precision", "orbital.ground_rejected", "loo_accuracy.orbital",
                          "orbital.confusion", "loo_accuracy.rover", "orbital.rock.precision_strict",
                          "orbital.ground_rejected_strict", "orbital.small_rock_rois", "orbital.rock.recall_by_diameter_m",
                          "orbital.rock.precision_by_coverage", "orbital.ground_rejected_by_coverage"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_EQ(j["orbital.rock.recall_by_diameter_m"].size(), 5u);
  EXPECT_DOUBLE_EQ(j["orbital.rock.recall_by_diameter_m"][1]["min"].get<double>(), 0.6);  // 1.2 x --min-rock-m
  EXPECT_DOUBLE_EQ(j["orbital.rock.recall_by_diameter_m"][3]["max"].get<double>(), 2.0);
  EXPECT_TRUE(j["orbital.rock.recall_by_diameter_m"][4]["max"].is_null()) << "the last bin is open";
  EXPECT_EQ(Run("eval roi --truth '" + scene + "/nothing'").exit_code, 1);
  // The stored model (trained with the default split) run without one: a warning, and the run goes on.
  r = Run("roi --tile 2 --restart " + config("split0", R"({"orbital": {"detector": {"split_blob_side_m": 0}}})"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: detector setting split_blobs_m 0 (the model was trained with 1.25)"), std::string::npos) << r.err;
  r = Run("roi --tile 2 --restart " + config("side035", R"({"orbital": {"detector": {"min_blob_side_m": 0.35}}})"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: detector setting min_blob_side_m 0.35 (the model was trained with 0.5)"), std::string::npos) << r.err;
  r = Run("roi --tile 2 --restart " + config("vote06", R"({"orbital": {"min_rock_vote_share": 0.6}})"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("rock vote share: 0.6 (given)"), std::string::npos) << r.out;
}

}  // namespace

// eval rock-masks: real-image layout (img_N.png + yellow mask_N.png) built from two simulated
// frames; JSON keys, and bad input -> exit 1 naming the folder or the store.
TEST_F(RoiCliTest, EvalRockMasksJsonAndErrors) {
  const fs::path images = *dir_ / "images";
  const int written = static_cast<int>(rovernav::testing::WriteRockMaskPairs(*scene_, images, 2).size());
  ASSERT_EQ(written, 2);
  auto r = RunCommand(kBinary + " eval rock-masks --leave-one-image-out --json --images '" + images.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"pixel_iou", "rock_recall", "rock_detected", "rock_precision", "truth_rocks", "mean_pixel_iou", "images",
                          "outline_iou", "outline_px", "mean_outline_iou", "rocks_outlined", "outlined_recall",
                          "outline_precision"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["images"].size(), 2u);
  EXPECT_GE(j["outline_px"].get<long long>(), j["predicted_px"].get<long long>()) << "outlines grow from the rock ROIs";
  r = RunCommand(kBinary + " eval rock-masks --leave-one-image-out --outline-min-grow-px 0 --images '" + images.string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("min_grow_px"), std::string::npos) << r.err;
  r = RunCommand(kBinary + " eval rock-masks --leave-one-image-out --images '" + (*dir_ / "nowhere").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nowhere: not a folder"), std::string::npos) << r.err;
  // A stored model that the store does not have.
  const std::string store = "'" + (*dir_ / "masks.sqlite").string() + "'";
  ASSERT_EQ(RunCommand(kBinary + " --store " + store + " ingest-orbital '" + (*scene_ / "orbital" / "ortho.tif").string() + "'").exit_code, 0);
  r = RunCommand(kBinary + " --store " + store + " eval rock-masks --model absent --images '" + images.string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("'absent' is not stored"), std::string::npos) << r.err;
}
