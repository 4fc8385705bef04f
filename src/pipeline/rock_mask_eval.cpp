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

void RockMaskScore::Add(const RockMaskScore& o) {
  predicted_px += o.predicted_px;
  truth_px += o.truth_px;
  intersection_px += o.intersection_px;
  union_px += o.union_px;
  truth_rocks += o.truth_rocks;
  rocks_found += o.rocks_found;
  rocks_detected += o.rocks_detected;
  rock_rois += o.rock_rois;
  rock_rois_on_rock += o.rock_rois_on_rock;
  rois += o.rois;
  outline_px += o.outline_px;
  outline_intersection_px += o.outline_intersection_px;
  outline_union_px += o.outline_union_px;
  rocks_outlined += o.rocks_outlined;
  outlines += o.outlines;
  outlines_correct += o.outlines_correct;
}

void ScoreRockOutline(const cv::Mat& outline8, const cv::Mat& truth8, int min_rock_area_px, RockMaskScore* score) {
  CV_Assert(outline8.type() == CV_8U && truth8.type() == CV_8U && outline8.size() == truth8.size());
  const cv::Mat outline = outline8 != 0, truth = truth8 != 0;
  score->outline_px = cv::countNonZero(outline);
  score->outline_intersection_px = cv::countNonZero(outline & truth);
  score->outline_union_px = cv::countNonZero(outline | truth);
  // Instances: the overlap of every (outline component, rock) pair, then IoU >= 0.5.
  cv::Mat outline_labels, outline_stats, rock_labels, rock_stats, centroids;
  const int n_outlines = cv::connectedComponentsWithStats(outline, outline_labels, outline_stats, centroids, 8, CV_32S);
  const int n_rocks = cv::connectedComponentsWithStats(truth, rock_labels, rock_stats, centroids, 8, CV_32S);
  std::map<std::pair<int, int>, int> overlap_px;
  for (int y = 0; y < outline.rows; ++y)
    for (int x = 0; x < outline.cols; ++x) {
      const int a = outline_labels.at<int>(y, x), b = rock_labels.at<int>(y, x);
      if (a > 0 && b > 0) ++overlap_px[{a, b}];
    }
  std::vector<bool> outlined(static_cast<std::size_t>(n_rocks), false), correct(static_cast<std::size_t>(n_outlines), false);
  for (const auto& [pair, px] : overlap_px) {
    const auto [a, b] = pair;
    const int united = outline_stats.at<int>(a, cv::CC_STAT_AREA) + rock_stats.at<int>(b, cv::CC_STAT_AREA) - px;
    if (2 * px < united) continue;
    outlined[static_cast<std::size_t>(b)] = true;
    correct[static_cast<std::size_t>(a)] = true;
  }
  for (int b = 1; b < n_rocks; ++b)
    if (rock_stats.at<int>(b, cv::CC_STAT_AREA) >= min_rock_area_px) score->rocks_outlined += outlined[static_cast<std::size_t>(b)];
  for (int a = 1; a < n_outlines; ++a) {
    if (outline_stats.at<int>(a, cv::CC_STAT_AREA) < min_rock_area_px) continue;
    ++score->outlines;
    score->outlines_correct += correct[static_cast<std::size_t>(a)];
  }
}

RockMaskScore ScoreRockMask(const cv::Mat& roi_labels, const std::vector<bool>& roi_is_rock, const cv::Mat& truth8,
                            int min_rock_area_px) {
  CV_Assert(roi_labels.type() == CV_32S && truth8.type() == CV_8U && roi_labels.size() == truth8.size());
  cv::Mat rocks, stats, centroids;
  const int n_components = cv::connectedComponentsWithStats(truth8 != 0, rocks, stats, centroids, 8, CV_32S);
  const std::size_t n_rois = roi_is_rock.size();
  // Per ROI: its pixels, those on any mask rock, and those on each rock.
  std::vector<int> roi_px(n_rois, 0), roi_on_rock_px(n_rois, 0);
  std::vector<std::map<int, int>> roi_px_per_rock(n_rois);
  RockMaskScore s;
  s.rois = static_cast<int>(n_rois);
  for (int y = 0; y < truth8.rows; ++y)
    for (int x = 0; x < truth8.cols; ++x) {
      const int roi = roi_labels.at<int>(y, x);
      const int rock = rocks.at<int>(y, x);
      const bool is_truth = rock > 0;
      bool is_predicted = false;
      if (roi > 0) {
        const auto i = static_cast<std::size_t>(roi - 1);
        CV_Assert(i < n_rois);
        is_predicted = roi_is_rock[i];
        ++roi_px[i];
        if (is_truth) {
          ++roi_on_rock_px[i];
          ++roi_px_per_rock[i][rock];
        }
      }
      s.predicted_px += is_predicted;
      s.truth_px += is_truth;
      s.intersection_px += is_predicted && is_truth;
      s.union_px += is_predicted || is_truth;
    }
  std::vector<bool> found(static_cast<std::size_t>(n_components), false), detected(found);
  for (std::size_t i = 0; i < n_rois; ++i) {
    if (roi_px[i] == 0) continue;
    if (roi_is_rock[i]) {
      ++s.rock_rois;
      s.rock_rois_on_rock += 2 * roi_on_rock_px[i] >= roi_px[i];
    }
    for (const auto& [rock, px] : roi_px_per_rock[i])
      if (2 * px >= roi_px[i]) {
        detected[static_cast<std::size_t>(rock)] = true;
        if (roi_is_rock[i]) found[static_cast<std::size_t>(rock)] = true;
      }
  }
  for (int c = 1; c < n_components; ++c) {
    if (stats.at<int>(c, cv::CC_STAT_AREA) < min_rock_area_px) continue;
    ++s.truth_rocks;
    s.rocks_found += found[static_cast<std::size_t>(c)];
    s.rocks_detected += detected[static_cast<std::size_t>(c)];
  }
  return s;
}

cv::Mat RockPixelsOfMask(const cv::Mat& mask_bgr8) {
  cv::Mat bgr = mask_bgr8;
  if (bgr.channels() == 1) cv::cvtColor(mask_bgr8, bgr, cv::COLOR_GRAY2BGR);
  cv::Mat rock;
  cv::inRange(bgr, cv::Scalar(0, 128, 128), cv::Scalar(127, 255, 255), rock);
  return rock;
}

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
