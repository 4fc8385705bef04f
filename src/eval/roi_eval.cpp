#include "eval/roi_eval.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/robust_stats.h"
#include "io/raster.h"
#include "eval/sim_truth.h"
#include "roi/blob_detector.h"
#include "roi/knn_classifier.h"
#include "sim/truth_layout.h"

namespace rovernav::eval {
namespace fs = std::filesystem;
namespace {

double Share(int num, int den) { return den > 0 ? static_cast<double>(num) / den : 0.0; }

void ScoreOrbital(const OrbitalRoiInput& input, const RoiEvalOptions& options, RoiEvaluation* e) {
  const fs::path truth = options.truth_dir;
  const store::TileRecord& tile = input.tile;
  const std::vector<store::OrbitalRoiRecord>& rois = input.rois;
  e->has_orbital = true;
  e->tile_id = tile.id.value;
  e->orbital_rois = static_cast<int>(rois.size());
  const fs::path labels_path = truth / sim::kOrthoLabelsTif;
  if (!fs::exists(labels_path)) throw InputError(labels_path.string() + ": missing");
  const cv::Mat labels = io::ReadRasterPixels(labels_path.string());
  if (labels.type() != CV_8U || labels.cols != tile.width || labels.rows != tile.height)
    throw InputError(labels_path.string() + ": not an 8-bit label raster of tile " + std::to_string(tile.id.value) + "'s size");
  const GeodeticToPixel to_pixel(tile.crs_wkt, tile.geotransform);

  const std::vector<TruthRock> rocks = ReadTruthRocks(truth / sim::kRocksCsv);
  // Don't-care rocks: from a pixel (smaller ones make no blob of their own) to the size limit.
  const cv::Mat small_rock_centres =
      RockCentres(rocks, tile.pixel_scale_m, options.min_rock_diameter_m, to_pixel, labels.size());

  const RockMatcher matcher(rocks, options.min_rock_diameter_m, tile.pixel_scale_m, to_pixel, labels.size());

  // Truth class per ROI from the label raster under its polygon, or rock when it matches a rock
  // of the size limit (the rule recall uses); a ground ROI over a rock below the size limit is a
  // don't-care, kept out of the confusion.
  std::vector<int> truth_class(rois.size(), 0);
  int coverage_rock_as_rock = 0, coverage_classified_rock = 0, coverage_ground = 0, coverage_ground_as_ground = 0;
  for (std::size_t i = 0; i < rois.size(); ++i) {
    const auto& r = rois[i];
    const cv::Rect box(r.box_x_px, r.box_y_px, r.box_w_px, r.box_h_px);
    cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
    std::vector<cv::Point> poly;
    for (std::size_t k = 0; k + 1 < r.polygon_px.size(); k += 2)
      poly.emplace_back(static_cast<int>(r.polygon_px[k]) - box.x, static_cast<int>(r.polygon_px[k + 1]) - box.y);
    if (!poly.empty()) cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
    cv::polylines(mask, poly, true, cv::Scalar(255));
    std::array<int, 3> counts{};
    const cv::Rect clipped = box & cv::Rect(0, 0, labels.cols, labels.rows);
    for (int y = clipped.y; y < clipped.y + clipped.height; ++y)
      for (int x = clipped.x; x < clipped.x + clipped.width; ++x) {
        const std::uint8_t l = labels.at<std::uint8_t>(y, x);
        if (!mask.at<std::uint8_t>(y - box.y, x - box.x) || l > 2) continue;
        ++counts[l];
      }
    const int coverage_class = roi::CoverageClass(counts);
    truth_class[i] = coverage_class != 1 && matcher.MatchesAny(box) ? 1 : coverage_class;
    const std::size_t predicted = static_cast<std::size_t>(roi::ClassFromName(r.roi_class));
    const bool dont_care = coverage_class == 0 && BoxHoldsMarkedPixel(small_rock_centres, box);
    if (truth_class[i] == 0 && dont_care) {
      ++e->orbital_small_rock_rois[predicted];
    } else {
      ++e->orbital_confusion[static_cast<std::size_t>(truth_class[i])][predicted];
    }
    // The earlier rule (docs/accuracy.md, "One matching rule"): the label coverage alone.
    if (coverage_class == 0 && !dont_care) {
      ++coverage_ground;
      coverage_ground_as_ground += predicted == 0;
    }
    coverage_rock_as_rock += coverage_class == 1 && predicted == 1;
    coverage_classified_rock += predicted == 1 && !dont_care;  // that rule's don't-cares left out
  }
  const Confusion& c = e->orbital_confusion;
  const std::array<int, 3>& small = e->orbital_small_rock_rois;
  const int classified_rock = c[0][1] + c[1][1] + c[2][1];
  e->orbital_rock_precision = Share(c[1][1], classified_rock);
  e->orbital_outcrop_precision = Share(c[2][2], c[0][2] + c[1][2] + c[2][2]);
  e->false_detections = c[0][0] + c[0][1] + c[0][2];
  e->orbital_ground_rejected = Share(c[0][0], e->false_detections);
  e->orbital_rock_precision_by_coverage = Share(coverage_rock_as_rock, coverage_classified_rock);
  e->orbital_ground_rejected_by_coverage = Share(coverage_ground_as_ground, coverage_ground);
  e->orbital_rock_precision_strict = Share(c[1][1], classified_rock + small[1]);
  e->orbital_ground_rejected_strict = Share(c[0][0] + small[0], e->false_detections + small[0] + small[1] + small[2]);

  // Rock recall, also by diameter: finer bins near the limit, where a rock is 2-3 pixels at 0.25 m/px
  // and most of the rocks of a power-law population are.
  const double m = options.min_rock_diameter_m;
  e->orbital_rock_recall_by_diameter = MakeRecallBins({m, 1.2 * m, 1.4 * m, 2 * m, 4 * m});
  int found = 0;
  for (const RockMatcher::Rock& rock : matcher.rocks()) {
    if (rock.pixel.x < 2 || rock.pixel.y < 2 || rock.pixel.x > tile.width - 3 || rock.pixel.y > tile.height - 3) continue;
    ++e->truth_rocks;
    bool detected = false, classified = false;
    for (const auto& r : rois) {
      if (!matcher.Matches(cv::Rect(r.box_x_px, r.box_y_px, r.box_w_px, r.box_h_px), rock)) continue;
      detected = true;
      classified |= r.roi_class == "rock";
    }
    found += classified;
    CountRecall(e->orbital_rock_recall_by_diameter, rock.diameter_m, classified);
    e->orbital_rock_detected += detected;
  }
  e->orbital_rock_recall = Share(found, e->truth_rocks);
  e->orbital_rock_detected = Share(static_cast<int>(e->orbital_rock_detected), e->truth_rocks);

  // Outcrop recall.
  const fs::path outcrops_path = truth / sim::kOutcropsJson;
  nlohmann::json outcrops;
  try {
    outcrops = nlohmann::json::parse(ReadFileText(outcrops_path));
  } catch (const nlohmann::json::exception& ex) {
    throw InputError(outcrops_path.string() + ": not valid JSON (" + ex.what() + ")");
  }
  int outcrops_found = 0;
  for (const auto& o : outcrops) {
    std::vector<cv::Point2f> poly;
    for (const auto& v : o.at("polygon_lonlat_deg")) {
      const cv::Point2d p = to_pixel(v.at(1).get<double>(), v.at(0).get<double>());
      poly.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    }
    if (poly.size() < 3) continue;
    const cv::Moments m = cv::moments(poly);
    if (m.m00 == 0) continue;
    const cv::Point2d centre(m.m10 / m.m00, m.m01 / m.m00);
    if (centre.x < 0 || centre.y < 0 || centre.x >= tile.width || centre.y >= tile.height) continue;
    ++e->truth_outcrops;
    for (const auto& r : rois) {
      if (r.roi_class != "outcrop") continue;
      if (cv::pointPolygonTest(poly, cv::Point2f(static_cast<float>(r.centroid_col_px), static_cast<float>(r.centroid_row_px)), true) >= -2) {
        ++outcrops_found;
        break;
      }
    }
  }
  e->orbital_outcrop_recall = Share(outcrops_found, e->truth_outcrops);
  e->loo_accuracy_orbital = input.loo_accuracy;
}

double Median(std::vector<double> v) { return v.empty() ? -1 : MedianInPlace(v); }

void ScoreRover(const RoverRoiInput& input, const RoiEvalOptions& options, RoiEvaluation* e) {
  const fs::path truth = options.truth_dir;
  const std::vector<store::LandmarkRecord>& landmarks = input.landmarks;
  e->has_rover = true;
  std::vector<Eigen::Vector2d> rover;
  for (const RoverRoiInput::Frame& f : input.frames) rover.push_back(f.rover_xy);
  auto in_range = [&](double x, double y) {
    for (const Eigen::Vector2d& p : rover)
      if ((p - Eigen::Vector2d(x, y)).norm() <= options.landmark_range_m) return true;
    return false;
  };
  const std::vector<TruthRock> rocks = ReadTruthRocks(truth / sim::kRocksCsv);
  auto reference = [](const TruthRock& r) { return Eigen::Vector3d(r.x_m, r.y_m, r.z_top_m - 0.5 * r.height_m); };
  std::vector<const store::LandmarkRecord*> rock_landmarks;
  for (const auto& l : landmarks)
    if (l.roi_class == "rock" && in_range(l.x_m, l.y_m)) rock_landmarks.push_back(&l);
  e->rover_landmarks = static_cast<int>(rock_landmarks.size());
  int found = 0;
  for (const TruthRock& r : rocks) {
    if (!r.visible || !in_range(r.x_m, r.y_m)) continue;
    ++e->rover_truth_rocks;
    for (const auto* l : rock_landmarks)
      if ((Eigen::Vector3d(l->x_m, l->y_m, l->z_m) - reference(r)).norm() <= std::max(0.5, r.diameter_m)) {
        ++found;
        break;
      }
  }
  e->rover_rock_recall = Share(found, e->rover_truth_rocks);
  int correct = 0;
  std::vector<double> errors;
  for (const auto* l : rock_landmarks) {
    const Eigen::Vector3d p(l->x_m, l->y_m, l->z_m);
    double nearest = 1e300;
    bool ok = false;
    for (const TruthRock& r : rocks) {
      const double d = (p - reference(r)).norm();
      nearest = std::min(nearest, d);
      ok |= d <= std::max(0.5, r.diameter_m);
    }
    correct += ok;
    if (nearest <= 1.0) errors.push_back(nearest);
  }
  e->rover_rock_precision = Share(correct, e->rover_landmarks);
  e->landmarks_matched = static_cast<int>(errors.size());
  e->landmarks_position_error_m = Median(errors);

  // Confusion of the per-frame ROIs against the truth label images (box under the label image).
  nlohmann::json index;
  try {
    index = nlohmann::json::parse(ReadFileText(truth / sim::kTruthIndex));
  } catch (const nlohmann::json::exception& ex) {
    throw InputError((truth / sim::kTruthIndex).string() + ": not valid JSON (" + ex.what() + ")");
  }
  std::map<std::pair<std::string, double>, std::string> label_of;
  for (const auto& f : index.value("frames", nlohmann::json::array()))
    if (f.contains("labels_left")) label_of[{f.value("rig", ""), f.at("timestamp_s").get<double>()}] = f.at("labels_left");
  for (const RoverRoiInput::Frame& f : input.frames) {
    const std::vector<store::RoverRoiRecord>& rois = f.rois;
    if (rois.empty()) continue;
    const auto it = label_of.find({f.rig, f.timestamp_s});
    if (it == label_of.end()) continue;
    const cv::Mat labels = cv::imread((truth / it->second).string(), cv::IMREAD_GRAYSCALE);
    if (labels.empty()) throw InputError((truth / it->second).string() + ": cannot read the label image");
    for (const auto& r : rois) {
      const cv::Rect box = cv::Rect(r.box_x_px, r.box_y_px, r.box_w_px, r.box_h_px) & cv::Rect(0, 0, labels.cols, labels.rows);
      std::array<int, 3> counts{};
      for (int y = box.y; y < box.y + box.height; ++y)
        for (int x = box.x; x < box.x + box.width; ++x) {
          const std::uint8_t l = labels.at<std::uint8_t>(y, x);
          if (l <= 2) ++counts[l];
        }
      const int t = roi::CoverageClass(counts);
      ++e->rover_confusion[static_cast<std::size_t>(t)][static_cast<std::size_t>(roi::ClassFromName(r.roi_class))];
    }
  }
  e->loo_accuracy_rover = input.loo_accuracy;
}

}  // namespace

void CheckRoiTruthFolder(const RoiEvalOptions& options) {
  if (options.truth_dir.empty() || !fs::is_directory(options.truth_dir))
    throw InputError(options.truth_dir + ": not a folder (--truth is the simulator's truth/ folder)");
}

RoiEvaluation ScoreRoi(const std::optional<OrbitalRoiInput>& orbital, const std::optional<RoverRoiInput>& rover,
                       const RoiEvalOptions& options) {
  CheckRoiTruthFolder(options);
  RoiEvaluation e;
  if (orbital) ScoreOrbital(*orbital, options, &e);
  if (rover) ScoreRover(*rover, options, &e);
  return e;
}

}  // namespace rovernav::eval
