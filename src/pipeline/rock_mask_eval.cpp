#include "pipeline/rock_mask_eval.h"

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "pipeline/figures.h"
#include "pipeline/roi_model.h"
#include "pipeline/roi_stage.h"
#include "roi/roi_features.h"

namespace rovernav::pipeline {
namespace fs = std::filesystem;
using eval::RockMaskScore;
using eval::RockPixelsOfMask;
using eval::ScoreRockMask;
using eval::ScoreRockOutline;

namespace {

cv::Mat ReadImage(const fs::path& path, int flags) {
  const cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty()) throw InputError(path.string() + ": cannot read the image");
  return m;
}

// One image pair, detected: its blobs' features and mask classes, and the label image of ROIs.
struct DetectedImage {
  std::string name;
  cv::Mat bgr, truth, roi_labels;  // roi_labels: the detector's blob labels, blob i = i + 1
  std::vector<roi::TrainingSample> blobs;
};

DetectedImage DetectImage(const std::string& name, const fs::path& image_path, const fs::path& mask_path,
                          const RockMaskEvalOptions& options) {
  DetectedImage out;
  out.name = name;
  if (!fs::exists(mask_path)) throw InputError(mask_path.string() + ": missing (the mask of " + image_path.filename().string() + ")");
  out.bgr = ReadImage(image_path, cv::IMREAD_COLOR);
  out.truth = RockPixelsOfMask(ReadImage(mask_path, cv::IMREAD_COLOR));
  if (out.truth.size() != out.bgr.size())
    throw InputError(mask_path.string() + ": " + std::to_string(out.truth.cols) + "x" + std::to_string(out.truth.rows) +
                     ", its image is " + std::to_string(out.bgr.cols) + "x" + std::to_string(out.bgr.rows));
  cv::Mat grey;
  cv::cvtColor(out.bgr, grey, cv::COLOR_BGR2GRAY);
  const roi::RoverDetection d = roi::DetectRoverRoisMono(grey, options.detector);
  const roi::FeatureImage fi = roi::MakeFeatureImage(grey, d.blobs.entropy);
  const roi::FeatureOptions features = RoverRoiRunOptions{}.features;  // as `rovernav roi --traverse`
  const cv::Mat mask_classes = out.truth / 255;                        // 1 rock, 0 ground
  for (std::size_t i = 0; i < d.blobs.blobs.size(); ++i) {
    const roi::Blob& blob = d.blobs.blobs[i];
    CV_Assert(blob.label == static_cast<int>(i) + 1);  // ScoreRockMask's ROI numbering
    roi::TrainingSample sample;
    sample.features = roi::ExtractFeatures(fi, blob.box, features);
    sample.label = roi::TruthClassOfBlob(mask_classes, d.blobs.labels, blob);
    out.blobs.push_back(std::move(sample));
  }
  out.roi_labels = d.blobs.labels;
  return out;
}

}  // namespace

RockMaskEvaluation EvaluateRockMasks(store::Store* store, const RockMaskEvalOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir = options.images_dir;
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": not a folder (--images holds img_N.png and mask_N.png)");
  if (options.min_rock_area_px < 1) throw InputError("eval rock-masks: --min-rock-area-px must be >= 1");
  if (const std::string p = options.detector.blobs.Validate(); !p.empty()) throw InputError("rover detector options: " + p);
  if (const std::string p = options.detector.saliency.Validate(); !p.empty()) throw InputError("saliency options: " + p);
  if (const std::string p = options.outline.Validate(); !p.empty()) throw InputError("rock outline options: " + p);
  if (!options.overlay_dir.empty() && !fs::is_directory(options.overlay_dir))
    throw InputError(options.overlay_dir + ": not a folder (--overlay-dir)");
  RockMaskEvaluation e;
  std::optional<ResolvedModel> stored;
  const roi::TrainOptions train = RoverRoiRunOptions{}.train;  // 4.2: {grey, Gabor, entropy}, k = 5
  if (options.leave_one_image_out) {
    e.model_name = "leave-one-image-out";
    e.feature_set = roi::FeatureSetName(train.feature_sets.front());
    e.k = train.k_candidates.front();
  } else {
    if (store == nullptr) throw InputError("eval rock-masks: no store to read the model from");
    RoiModelChoice choice;
    choice.name = options.model;
    stored = ResolveRoiModel(*store, "rover", choice, nullptr);
    e.model_name = stored->summary.name;
    e.feature_set = stored->summary.feature_set;
    e.k = stored->summary.k;
    e.training_samples = stored->summary.training_samples;
  }
  std::map<std::string, fs::path> image_paths;  // N -> img_N.png, in name order
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind("img_", 0) == 0 && entry.path().extension() == ".png")
      image_paths[file.substr(4, file.size() - 8)] = entry.path();
  }
  if (image_paths.empty()) throw InputError(dir.string() + ": no img_N.png image");
  if (options.leave_one_image_out && image_paths.size() < 2)
    throw InputError(dir.string() + ": leave-one-image-out needs two image pairs or more");
  std::vector<DetectedImage> images;
  for (const auto& [name, path] : image_paths) images.push_back(DetectImage(name, path, dir / ("mask_" + name + ".png"), options));
  int training_samples_sum = 0;  // leave-one-image-out, over the held-out images
  for (std::size_t i = 0; i < images.size(); ++i) {
    const DetectedImage& image = images[i];
    std::optional<roi::KnnModel> held_out;
    if (options.leave_one_image_out) {
      std::vector<roi::TrainingSample> others;
      for (std::size_t j = 0; j < images.size(); ++j)
        if (j != i) others.insert(others.end(), images[j].blobs.begin(), images[j].blobs.end());
      try {
        held_out = roi::TrainKnn(others, train).model;
      } catch (const InputError& ex) {
        throw InputError(dir.string() + ": cannot train without img_" + image.name + ".png (" + ex.what() + ")");
      }
      training_samples_sum += held_out->train.rows;
    }
    const roi::KnnModel& model = held_out ? *held_out : stored->model;
    std::vector<bool> is_rock;
    for (const roi::TrainingSample& blob : image.blobs) is_rock.push_back(model.Predict(blob.features).label == roi::kRockClass);
    RockMaskImageResult r;
    r.name = image.name;
    r.width = image.bgr.cols;
    r.height = image.bgr.rows;
    r.score = ScoreRockMask(image.roi_labels, is_rock, image.truth, options.min_rock_area_px);
    cv::Mat seeds(image.roi_labels.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < seeds.rows; ++y)
      for (int x = 0; x < seeds.cols; ++x) {
        const int roi = image.roi_labels.at<int>(y, x);
        if (roi > 0 && is_rock[static_cast<std::size_t>(roi - 1)]) seeds.at<std::uint8_t>(y, x) = 255;
      }
    const cv::Mat outline = roi::OutlineRocks(image.bgr, seeds, options.outline);
    ScoreRockOutline(outline, image.truth, options.min_rock_area_px, &r.score);
    e.total.Add(r.score);
    e.mean_iou += r.score.Iou() / static_cast<double>(images.size());
    e.mean_outline_iou += r.score.OutlineIou() / static_cast<double>(images.size());
    if (!options.overlay_dir.empty())
      RockMaskOverlayFigure(image.bgr, seeds, image.truth, outline, "Rock ROIs and outlines on img_" + image.name + ".png")
          .Save((fs::path(options.overlay_dir) / ("rocks_" + image.name + ".png")).string());
    e.images.push_back(r);
  }
  if (options.leave_one_image_out) e.training_samples = training_samples_sum / static_cast<int>(images.size());
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return e;
}

}  // namespace rovernav::pipeline
