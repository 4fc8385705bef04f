#include "fpga_model/workload.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "fpga_model/paper_constants.h"

namespace rovernav::fpga {

const char* ModeName(Mode mode) {
  switch (mode) {
    case Mode::kLocalization: return "localization";
    case Mode::kMapping: return "mapping";
    case Mode::kHazard: return "hazard";
  }
  return "?";
}

Mode ParseMode(const std::string& name) {
  if (name == "localization") return Mode::kLocalization;
  if (name == "mapping") return Mode::kMapping;
  if (name == "hazard") return Mode::kHazard;
  throw InputError("unknown mode '" + name + "' (localization, mapping or hazard)");
}

Workload Workload::Paper(PaperCase which) {
  Workload w;
  if (which == PaperCase::kMapping) {
    w.mode = Mode::kMapping;
    w.image_width = w.image_height = paper::kMapSide;
    w.images = 2 * paper::kMapPairs;
    w.pairs = paper::kMapPairs;
    w.pixel_planes = static_cast<int64_t>(paper::kMapPixelPlanes);
    w.window_px = paper::kMapWindowPx;
    w.pyramid_level = 0;
    return w;
  }
  w.mode = Mode::kLocalization;
  w.image_width = paper::kLocWidth;
  w.image_height = paper::kLocHeight;
  w.images = paper::kLocImages;
  w.pixels_convolved = int64_t{paper::kLocImages} * paper::kLocWidth * paper::kLocHeight;
  // Both variants detect ~1500 corners per image on HW; the LEON then thresholds or runs ANMS
  // down to the 1243 features per image that the 5.2 timings refer to.
  w.corners_before_selection = int64_t{paper::kLocImages} * paper::kHwSelectedPerImage;
  w.corners_after_selection = int64_t{paper::kLocImages} * paper::kFeaturesPerImage;
  w.descriptors = w.corners_after_selection;
  const int64_t n = paper::kFeaturesPerImage;
  w.pairs_per_matching_step.assign(paper::kMatchingSteps, n * n);
  w.ransac_iterations = paper::kRansacIterations;
  w.triangulated_points = paper::kControlPoints;
  w.selection = which == PaperCase::kLocalizationAnms ? Selection::kAnms : Selection::kThreshold;
  return w;
}

std::string Workload::Validate() const {
  if (image_width <= 0 || image_height <= 0) return "image_width and image_height must be positive";
  if (images <= 0) return "images must be positive";
  const int64_t counts[] = {pixels_convolved, corners_before_selection, corners_after_selection,
                            descriptors, ransac_iterations, triangulated_points, pixel_planes,
                            pixels_filtered, boxes, template_match_area, fast_corners, pairs_compared, disparity_ops};
  for (int64_t c : counts)
    if (c < 0) return "workload counters must be non-negative";
  if (disparity_window_px <= 0) return "disparity_window_px must be positive";
  for (int64_t p : pairs_per_matching_step)
    if (p < 0) return "pairs_per_matching_step entries must be non-negative";
  if (mode == Mode::kMapping) {
    if (pairs <= 0) return "mapping needs pairs > 0";
    if (window_px <= 0) return "window_px must be positive";
    if (pyramid_level < 0 || pyramid_level > 8) return "pyramid_level must be in 0..8";
  }
  return "";
}

int64_t Workload::TotalPairs() const {
  int64_t total = 0;
  for (int64_t p : pairs_per_matching_step) total += p;
  return total;
}

int64_t Workload::LevelPixels() const {
  const int64_t w = std::max<int64_t>(1, int64_t{image_width} >> pyramid_level);
  const int64_t h = std::max<int64_t>(1, int64_t{image_height} >> pyramid_level);
  return w * h;
}

int64_t PaperRawCornersPerImage() {
  // n (n - 1) / 2 * c = 3 s * IPS  ->  n = (1 + sqrt(1 + 8 * pairs)) / 2
  const double pairs = paper::kAnmsSecondsPerImageRaw * paper::kLeonIps / paper::kLeonAnmsInstrPerPair;
  return static_cast<int64_t>(std::llround((1.0 + std::sqrt(1.0 + 8.0 * pairs)) / 2.0));
}

nlohmann::json ToJson(const Workload& w) {
  return {{"mode", ModeName(w.mode)},
          {"image_width", w.image_width},
          {"image_height", w.image_height},
          {"images", w.images},
          {"pixels_convolved", w.pixels_convolved},
          {"corners_before_selection", w.corners_before_selection},
          {"corners_after_selection", w.corners_after_selection},
          {"descriptors", w.descriptors},
          {"pairs_per_matching_step", w.pairs_per_matching_step},
          {"ransac_iterations", w.ransac_iterations},
          {"triangulated_points", w.triangulated_points},
          {"selection", w.selection == Selection::kAnms ? "anms" : "threshold"},
          {"pairs", w.pairs},
          {"pixel_planes", w.pixel_planes},
          {"window_px", w.window_px},
          {"pyramid_level", w.pyramid_level},
          {"pixels_filtered", w.pixels_filtered},
          {"boxes", w.boxes},
          {"template_match_area", w.template_match_area},
          {"fast_corners", w.fast_corners},
          {"pairs_compared", w.pairs_compared},
          {"disparity_ops", w.disparity_ops},
          {"disparity_window_px", w.disparity_window_px}};
}

Workload WorkloadFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source + ": a workload must be a JSON object");
  Workload w;
  try {
    if (j.contains("mode")) w.mode = ParseMode(j.at("mode").get<std::string>());
    auto get = [&](const char* key, auto& field) {
      if (j.contains(key)) field = j.at(key).get<std::remove_reference_t<decltype(field)>>();
    };
    get("image_width", w.image_width);
    get("image_height", w.image_height);
    get("images", w.images);
    get("pixels_convolved", w.pixels_convolved);
    get("corners_before_selection", w.corners_before_selection);
    get("corners_after_selection", w.corners_after_selection);
    get("descriptors", w.descriptors);
    get("pairs_per_matching_step", w.pairs_per_matching_step);
    get("ransac_iterations", w.ransac_iterations);
    get("triangulated_points", w.triangulated_points);
    if (j.contains("selection")) {
      const std::string s = j.at("selection").get<std::string>();
      if (s != "anms" && s != "threshold") throw InputError("selection must be 'anms' or 'threshold'");
      w.selection = s == "anms" ? Selection::kAnms : Selection::kThreshold;
    }
    get("pairs", w.pairs);
    get("pixel_planes", w.pixel_planes);
    get("window_px", w.window_px);
    get("pyramid_level", w.pyramid_level);
    get("pixels_filtered", w.pixels_filtered);
    get("boxes", w.boxes);
    get("template_match_area", w.template_match_area);
    get("fast_corners", w.fast_corners);
    get("pairs_compared", w.pairs_compared);
    get("disparity_ops", w.disparity_ops);
    get("disparity_window_px", w.disparity_window_px);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": bad workload: " + e.what());
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
  if (std::string problem = w.Validate(); !problem.empty()) throw InputError(source + ": " + problem);
  return w;
}

}  // namespace rovernav::fpga
