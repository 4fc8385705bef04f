#pragma once
// What one navigation step asked of the computer: the workload counters the VO, mapping and
// hazard pipelines record (issues 4-6), and the paper's own workload (000_a9c6031ef00979ae.txt 5.2).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace rovernav::fpga {

enum class Mode { kLocalization, kMapping, kHazard };
// How the "collect corners" block of Figure 3 picks features: adaptive threshold or ANMS.
enum class Selection { kThreshold, kAnms };
// The workloads the paper reports: Figure 3 at 2 FPS, the ANMS variant at 1 FPS, mapping.
enum class PaperCase { kLocalization, kLocalizationAnms, kMapping };

const char* ModeName(Mode mode);
Mode ParseMode(const std::string& name);  // "localization" | "mapping" | "hazard"; InputError otherwise

struct Workload {
  Mode mode = Mode::kLocalization;
  // Common: the images of one step (a stereo pair has images = 2).
  int image_width = 0;   // pixels, at full resolution
  int image_height = 0;  // pixels
  int images = 2;        // images entering the pipeline in this step

  // Localization (issue 4 counters). Counts are per step, summed over the images.
  int64_t pixels_convolved = 0;          // pixels entering the Harris pipeline
  int64_t corners_before_selection = 0;  // corners out of Harris (sent to "collect corners")
  int64_t corners_after_selection = 0;   // corners kept for description
  int64_t descriptors = 0;               // SIFT descriptors computed
  std::vector<int64_t> pairs_per_matching_step;  // descriptor pairs compared, one entry per matching
  int64_t ransac_iterations = 0;         // RANSAC hypotheses scored
  int64_t triangulated_points = 0;       // control points (matches triangulated at t and t+1)
  Selection selection = Selection::kThreshold;

  // Mapping (issue 5 counters).
  int pairs = 1;                 // stereo pairs swept in this step
  int64_t pixel_planes = 0;      // pixels x planes evaluated, all pairs
  int window_px = 5;             // photo-consistency window side
  int pyramid_level = 0;         // 0 = full resolution, each level halves width and height

  // Hazard (issue 6 counters).
  int64_t pixels_filtered = 0;       // pixels through the pre-filter
  int64_t boxes = 0;                 // candidate boxes
  int64_t template_match_area = 0;   // pixel comparisons of the left-right template match
  int64_t fast_corners = 0;          // FAST corners inside the boxes
  int64_t pairs_compared = 0;        // descriptor pairs compared (descriptors counted above)
  int64_t disparity_ops = 0;         // dense path: pixels x disparities of block matching
  int disparity_window_px = 9;       // its SAD window side

  // The paper's workload for one step of the given case.
  static Workload Paper(PaperCase which);
  // Empty when the counters are consistent (non-negative, image size set for the mode).
  std::string Validate() const;

  int64_t TotalPairs() const;
  // Pixels of one image at the pyramid level.
  int64_t LevelPixels() const;
};

// The raw Harris corners per image at which ANMS costs the paper's "3sec per image" under the
// model's quadratic ANMS (docs/fpga_model.md, "ANMS").
int64_t PaperRawCornersPerImage();

nlohmann::json ToJson(const Workload& workload);
// Parses what ToJson writes; missing keys keep their defaults. InputError naming `source`.
Workload WorkloadFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace rovernav::fpga
