#include "stereo/anytime.h"

#include <algorithm>
#include <stdexcept>

namespace rovernav::stereo {
namespace {

constexpr int kCoarsestLevel = 4;

cv::Size SizeAtLevel(cv::Size size, int level) {
  for (int i = 0; i < level; ++i) size = cv::Size((size.width + 1) / 2, (size.height + 1) / 2);
  return size;
}

}  // namespace

std::string AnytimeModel::Validate() const {
  if (!(seconds_per_pixel_plane_warped > 0) || !(seconds_per_pixel_plane_shifted > 0)) {
    return "seconds per pixel-plane must be positive";
  }
  if (min_planes < 2) return "min_planes must be >= 2";
  if (!(refinement_factor >= 1)) return "refinement_factor must be >= 1";
  return {};
}

double PredictSweepSeconds(const SweepOptions& options, cv::Size image_size, const AnytimeModel& model) {
  const cv::Size size = SizeAtLevel(image_size, options.pyramid_level);
  const double per = model.rectified ? model.seconds_per_pixel_plane_shifted : model.seconds_per_pixel_plane_warped;
  const double refinement = options.refine_step_px > 0 ? model.refinement_factor : 1.0;
  const double sweeps = options.left_right_check ? 2.0 : 1.0;
  return refinement * sweeps * per * static_cast<double>(size.area()) * options.num_planes;
}

SweepOptions AnytimeOptionsForBudget(double budget_s, cv::Size image_size, const SweepOptions& base,
                                     const AnytimeModel& model) {
  if (!(budget_s > 0)) throw std::invalid_argument("anytime sweep: budget_s must be positive");
  if (const std::string p = base.Validate(); !p.empty()) throw std::invalid_argument("SweepOptions: " + p);
  if (const std::string p = model.Validate(); !p.empty()) throw std::invalid_argument("AnytimeModel: " + p);
  SweepOptions o = base;
  for (int level = 0; level <= kCoarsestLevel; ++level) {
    o.pyramid_level = level;
    o.num_planes = std::max(model.min_planes, base.num_planes >> level);
    const cv::Size size = SizeAtLevel(image_size, level);
    if (size.width < o.window_size || size.height < o.window_size) break;
    if (PredictSweepSeconds(o, image_size, model) <= budget_s) return o;
  }
  // Nothing fits at full depth precision: fewer planes at the coarsest usable level.
  o.pyramid_level = std::max(0, o.pyramid_level);
  while (o.pyramid_level > 0 && (SizeAtLevel(image_size, o.pyramid_level).width < o.window_size ||
                                 SizeAtLevel(image_size, o.pyramid_level).height < o.window_size)) {
    --o.pyramid_level;
  }
  const double per_plane = PredictSweepSeconds(o, image_size, model) / o.num_planes;
  o.num_planes = std::clamp(static_cast<int>(budget_s / per_plane), model.min_planes, o.num_planes);
  return o;
}

}  // namespace rovernav::stereo
