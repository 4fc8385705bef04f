// eval rock-masks: the overlay figure, and the whole run over a simulated frame written out as a
// marsdata-v2 image/mask pair, with its error paths (tests/eval/rock_mask_score_test.cpp has the
// scoring rule).
#include "pipeline/rock_mask_eval.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/rock_masks.h"
#include "common/test_traverse.h"
#include "tiny_scene_fixture.h"
#include "core/error.h"
#include "pipeline/figures.h"
#include "pipeline/ingest.h"
#include "pipeline/roi_stage.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

// The rock-mask overlay is a titled figure: the legend lists what is drawn, the rock ROIs' pixels
// are tinted and the rest of the image is left as it was.
TEST(RockMaskOverlayFigure, LegendListsOnlyWhatIsDrawnAndTintsTheRockRois) {
  cv::Mat bgr(60, 80, CV_8UC3, cv::Scalar(90, 100, 110));
  cv::Mat rock = cv::Mat::zeros(bgr.size(), CV_8U), truth = rock.clone(), outline = rock.clone();
  rock(cv::Rect(10, 10, 8, 8)).setTo(255);
  truth(cv::Rect(9, 9, 12, 12)).setTo(255);
  outline(cv::Rect(9, 9, 11, 11)).setTo(255);
  plot::Figure all = RockMaskOverlayFigure(bgr, rock, truth, outline, "all");
  EXPECT_EQ(all.axes(0).LegendLabels(),
            (std::vector<std::string>{"ROIs classified rock", "truth mask outline", "outline grown from the rock ROIs"}));
  const cv::Mat none = cv::Mat::zeros(bgr.size(), CV_8U);
  plot::Figure truth_only = RockMaskOverlayFigure(bgr, none, truth, none, "truth only");
  EXPECT_EQ(truth_only.axes(0).LegendLabels(), std::vector<std::string>{"truth mask outline"});

  const fs::path png = fs::path(rovernav::testing::MakeScratchDir("rock-mask-overlay")) / "rocks.png";
  all.Save(png.string());
  const cv::Mat drawn = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(drawn.empty());
  EXPECT_GE(drawn.cols, 900) << "readable without zooming, whatever the image's size";
  // The image is enlarged into the axes: its untinted grey (B 90, G 100, R 110) and the tint, whose
  // red exceeds its blue by far, are both on the canvas.
  int grey = 0, tinted = 0;
  for (int y = 0; y < drawn.rows; ++y)
    for (int x = 0; x < drawn.cols; ++x) {
      const cv::Vec3b p = drawn.at<cv::Vec3b>(y, x);
      grey += p == cv::Vec3b(90, 100, 110);
      tinted += p[2] > p[0] + 80 && p[2] > 150;
    }
  EXPECT_GT(grey, 1000);
  EXPECT_GT(tinted, 100);
  fs::remove_all(png.parent_path());
}

class RockMaskEvalTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("rock-masks"));
    scene_ = new fs::path(rovernav::testing::TinyScene(*dir_));
    // A rover model trained on the scene's labelled frames, as `roi --traverse --train-from` does.
    store_path_ = new fs::path(*dir_ / "model.sqlite");
    store::Store store(store_path_->string());
    IngestOptions ingest;
    ingest.show_progress = false;
    IngestTraverse(store, *scene_ / "traverse", ingest);
    RoverRoiRunOptions o;
    o.rig = "navcam";
    o.show_progress = false;
    o.pose_source = PoseSource::kTruth;
    o.model.name = "rover";
    o.model.train_from = scene_->string();
    o.detector.saliency.grid_cols = 16;
    o.min_depth_m = 3.0;
    o.min_spacing_m = 1e6;  // the model is what matters here
    RunRoverRoi(store, o);
    // Two labelled left frames with rocks as img_1.png and img_2.png, their rock labels as
    // yellow masks.
    rock_pixels_ = rovernav::testing::WriteRockMaskPairs(*scene_, *dir_ / "images", 2);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
    delete store_path_;
  }
  RockMaskEvalOptions Options() const {
    RockMaskEvalOptions o;
    o.images_dir = (*dir_ / "images").string();
    o.model = "rover";
    o.detector.saliency.grid_cols = 16;
    return o;
  }
  static fs::path* dir_;    // this suite's scratch space
  static fs::path* scene_;  // read only: shared by test processes
  static fs::path* store_path_;
  static std::vector<int> rock_pixels_;  // per image written
};
fs::path* RockMaskEvalTest::dir_ = nullptr;
fs::path* RockMaskEvalTest::scene_ = nullptr;
fs::path* RockMaskEvalTest::store_path_ = nullptr;
std::vector<int> RockMaskEvalTest::rock_pixels_;

TEST_F(RockMaskEvalTest, ScoresSimulatedFramesAgainstTheirRockMasks) {
  ASSERT_EQ(rock_pixels_.size(), 2u) << "fewer than two tiny-scene frames with rocks";
  store::Store store(store_path_->string(), store::OpenMode::kReadOnly);
  RockMaskEvalOptions o = Options();
  o.overlay_dir = dir_->string();
  const RockMaskEvaluation e = EvaluateRockMasks(&store, o);
  ASSERT_EQ(e.images.size(), 2u);
  EXPECT_EQ(e.images[0].name, "1");
  EXPECT_EQ(e.k, 5);
  EXPECT_GT(e.training_samples, 0);
  const rovernav::eval::RockMaskScore& s = e.total;
  EXPECT_EQ(e.images[0].score.truth_px, rock_pixels_[0]);
  EXPECT_EQ(s.truth_px, rock_pixels_[0] + rock_pixels_[1]);
  EXPECT_EQ(s.rois, e.images[0].score.rois + e.images[1].score.rois);
  EXPECT_GT(s.truth_rocks, 0);
  // The detector finds some of the simulated rocks, and the simulator-trained model keeps some.
  EXPECT_GT(s.rocks_detected, 0);
  EXPECT_GT(s.rocks_found, 0);
  EXPECT_GT(s.Iou(), 0.0);
  EXPECT_LE(s.rocks_found, s.rocks_detected);
  EXPECT_NEAR(e.mean_iou, (e.images[0].score.Iou() + e.images[1].score.Iou()) / 2, 1e-12);
  // The outlines grow from the rock ROIs: at least their pixels, and an IoU of their own.
  EXPECT_GE(s.outline_px, s.predicted_px);
  EXPECT_LE(s.outline_intersection_px, std::min(s.outline_px, s.truth_px));
  EXPECT_GT(s.OutlineIou(), 0.0);
  EXPECT_LE(s.rocks_outlined, s.truth_rocks);
  EXPECT_LE(s.outlines_correct, s.outlines);
  EXPECT_NEAR(e.mean_outline_iou, (e.images[0].score.OutlineIou() + e.images[1].score.OutlineIou()) / 2, 1e-12);
  const cv::Mat overlay = cv::imread((*dir_ / "rocks_1.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(overlay.empty());
  EXPECT_GT(overlay.cols, e.images[0].width) << "a figure around the image, not the image itself";
  // Leave one image out: each frame classified by a model of the other frame's blobs; the same
  // detections, so the same truth and detector recall.
  o.leave_one_image_out = true;
  const RockMaskEvaluation held_out = EvaluateRockMasks(nullptr, o);
  EXPECT_EQ(held_out.model_name, "leave-one-image-out");
  EXPECT_EQ(held_out.feature_set, "grey+entropy+gabor");
  EXPECT_GT(held_out.training_samples, 0);
  EXPECT_EQ(held_out.total.truth_rocks, s.truth_rocks);
  EXPECT_EQ(held_out.total.rocks_detected, s.rocks_detected);
  EXPECT_EQ(held_out.total.rois, s.rois);
  EXPECT_GT(held_out.total.rocks_found, 0);
}

TEST_F(RockMaskEvalTest, BadInputNamesTheFile) {
  store::Store store(store_path_->string(), store::OpenMode::kReadOnly);
  auto message = [&](const RockMaskEvalOptions& o) {
    try {
      EvaluateRockMasks(&store, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  RockMaskEvalOptions o = Options();
  o.images_dir = (*dir_ / "nowhere").string();
  EXPECT_NE(message(o).find("nowhere: not a folder"), std::string::npos) << message(o);
  o = Options();
  o.model = "missing";
  EXPECT_NE(message(o).find("'missing' is not stored"), std::string::npos) << message(o);
  o = Options();
  o.outline.min_grow_px = 0;
  EXPECT_NE(message(o).find("rock outline options: min_grow_px"), std::string::npos) << message(o);
  o = Options();
  o.min_rock_area_px = 0;
  EXPECT_NE(message(o).find("--min-rock-area-px"), std::string::npos);
  const fs::path bad = *dir_ / "bad";
  fs::create_directories(bad);
  o.min_rock_area_px = 50;
  o.images_dir = bad.string();
  EXPECT_NE(message(o).find("no img_N.png"), std::string::npos) << message(o);
  EXPECT_THROW(EvaluateRockMasks(nullptr, o), InputError);  // a stored model needs the store
  fs::copy_file(*dir_ / "images" / "img_1.png", bad / "img_7.png");
  o.leave_one_image_out = true;
  EXPECT_NE(message(o).find("needs two image pairs"), std::string::npos) << message(o);
  o.leave_one_image_out = false;
  EXPECT_NE(message(o).find("mask_7.png: missing"), std::string::npos) << message(o);
  cv::imwrite((bad / "mask_7.png").string(), cv::Mat(5, 5, CV_8UC3, cv::Scalar(0, 255, 255)));
  EXPECT_NE(message(o).find("mask_7.png: 5x5, its image is"), std::string::npos) << message(o);
  std::ofstream(bad / "mask_7.png") << "not a png";
  EXPECT_NE(message(o).find("mask_7.png: cannot read the image"), std::string::npos) << message(o);
}

}  // namespace
}  // namespace rovernav::pipeline
