#include "eval/hazard_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/robust_stats.h"

namespace rovernav::eval {
namespace {

// A truth rock as the evaluation uses it: site-frame (x, y) and radius.
struct HazardRock {
  long long id = 0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double radius_m = 0, height_m = 0;
};

std::vector<HazardRock> HazardRocks(const std::vector<TruthRock>& truth_rocks) {
  std::vector<HazardRock> rocks;
  for (const TruthRock& r : truth_rocks) {
    rocks.push_back({r.id, Eigen::Vector2d(r.x_m, r.y_m), 0.5 * r.diameter_m, r.height_m});
  }
  return rocks;
}

}  // namespace

void CheckHazardEvalOptions(const HazardEvalOptions& options) {
  if (!(options.beta > 0) || !(options.match_tolerance_m >= 0) || !(options.near_range_m > 0)) {
    throw InputError("eval hazard: need beta > 0, match tolerance >= 0, near range > 0");
  }
  if (!(options.dont_care_m >= 0) || !std::isfinite(options.dont_care_m))
    throw InputError("--dont-care-m must be a finite margin >= 0 (metres)");
  if (!(options.obstacle_range_m > 0) || !std::isfinite(options.obstacle_range_m))
    throw InputError("the obstacle range must be > 0 metres");
}

namespace {

double FBeta(double precision, double recall, double beta) {
  const double b2 = beta * beta;
  return precision + recall > 0 ? (1 + b2) * precision * recall / (b2 * precision + recall) : 0;
}

// 001 section 3.1: the obstacles of the traverse are the rocks at least threshold + margin tall
// whose centre the propagated field of view (depth obstacle_range_m) covered; a detected object
// is a true positive on the obstacles it hits, nothing on a don't-care rock (threshold to
// threshold + margin), a false positive otherwise. Precision and recall count obstacles, as the
// paper's "13 of 14 obstacles with 2 false positives".
HazardObjectScore ScoreObjects(const HazardRun& run, const std::vector<HazardRock>& rocks,
                               const std::vector<std::vector<Eigen::Vector2d>>& components, double threshold_m,
                               const HazardEvalOptions& options) {
  std::vector<std::vector<Eigen::Vector2d>> fovs;
  for (const Rigid3d& T : run.T_site_body)
    fovs.push_back(hazard::OccupancyGrid::FieldOfView(T, run.rig, options.obstacle_range_m));
  enum class Kind { kBelow, kDontCare, kObstacle };
  const double obstacle_m = threshold_m + options.dont_care_m;
  std::vector<Kind> kind(rocks.size(), Kind::kBelow);
  std::vector<double> closest(rocks.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < rocks.size(); ++i) {
    for (const auto& fov : fovs)
      if (hazard::OccupancyGrid::InFieldOfView(fov, rocks[i].xy))
        closest[i] = std::min(closest[i], (rocks[i].xy - fov[0]).norm());
    if (rocks[i].height_m >= obstacle_m) {
      kind[i] = Kind::kObstacle;
    } else if (rocks[i].height_m >= threshold_m) {
      kind[i] = Kind::kDontCare;
    }
  }
  HazardObjectScore s;
  std::vector<bool> detected(rocks.size(), false);
  for (const auto& cells : components) {
    bool obstacle = false, dont_care = false;
    for (std::size_t i = 0; i < rocks.size(); ++i) {
      bool hit = false;
      for (const auto& p : cells) hit = hit || (p - rocks[i].xy).norm() <= rocks[i].radius_m + options.match_tolerance_m;
      if (!hit) continue;
      // A rock outside the field of view the evaluation covers is neither obstacle nor false
      // positive: the detection on it counts as a don't-care.
      if (kind[i] == Kind::kObstacle && std::isfinite(closest[i])) {
        obstacle = true;
        detected[i] = true;
      } else if (kind[i] != Kind::kBelow) {
        dont_care = true;
      }
    }
    s.fp += !obstacle && !dont_care;
  }
  for (std::size_t i = 0; i < rocks.size(); ++i) {
    if (!std::isfinite(closest[i])) continue;
    if (kind[i] == Kind::kDontCare) ++s.dont_care;
    if (kind[i] != Kind::kObstacle) continue;
    if (detected[i]) {
      ++s.tp;
    } else {
      ++s.fn;
      s.missed_within_5m += closest[i] <= options.near_range_m;
    }
  }
  s.precision = s.tp + s.fp > 0 ? static_cast<double>(s.tp) / (s.tp + s.fp) : 0;
  s.recall = s.tp + s.fn > 0 ? static_cast<double>(s.tp) / (s.tp + s.fn) : 0;
  s.f_beta = FBeta(s.precision, s.recall, options.beta);
  return s;
}

}  // namespace

HazardEvaluation ScoreHazard(const HazardRun& run, const std::vector<TruthRock>& truth_rocks,
                             const HazardEvalOptions& options) {
  CheckHazardEvalOptions(options);
  const std::vector<HazardRock> rocks = HazardRocks(truth_rocks);
  const hazard::OccupancyGrid& grid = *run.final_grid;
  HazardEvaluation e;
  e.frames = static_cast<int>(run.frames.size());
  e.depth_source = run.depth_source;
  e.height_threshold_m = options.height_threshold_m >= 0 ? options.height_threshold_m : run.grid.height_threshold_m;

  // Truth: rocks taller than the threshold with the centre inside the propagated field of view
  // (the union of every frame's triangle); closest_m: their nearest in-FOV range from a camera.
  std::vector<std::vector<Eigen::Vector2d>> fovs;
  for (const Rigid3d& T : run.T_site_body) fovs.push_back(hazard::OccupancyGrid::FieldOfView(T, run.rig, run.grid.fov_depth_m));
  std::vector<std::size_t> truth;
  std::vector<double> closest;
  for (std::size_t i = 0; i < rocks.size(); ++i) {
    if (!(rocks[i].height_m > e.height_threshold_m)) continue;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& fov : fovs) {
      if (hazard::OccupancyGrid::InFieldOfView(fov, rocks[i].xy))
        nearest = std::min(nearest, (rocks[i].xy - fov[0]).norm());
    }
    if (std::isfinite(nearest)) {
      truth.push_back(i);
      closest.push_back(nearest);
    }
  }
  e.truth_rocks = static_cast<int>(truth.size());

  // Detections: 8-connected components of the final obstacle map.
  cv::Mat labels;
  const int n_labels = cv::connectedComponents(grid.ObstacleMask(), labels, 8, CV_32S);
  e.obstacles = n_labels - 1;
  std::vector<std::vector<Eigen::Vector2d>> components(static_cast<std::size_t>(std::max(0, e.obstacles)));
  for (int iy = 0; iy < labels.rows; ++iy) {
    for (int ix = 0; ix < labels.cols; ++ix) {
      const int l = labels.at<int>(iy, ix);
      if (l > 0) components[static_cast<std::size_t>(l - 1)].push_back(grid.CellCenter(ix, iy));
    }
  }
  auto hits = [&](const std::vector<Eigen::Vector2d>& cells, const HazardRock& rock) {
    for (const auto& p : cells) {
      if ((p - rock.xy).norm() <= rock.radius_m + options.match_tolerance_m) return true;
    }
    return false;
  };
  std::vector<bool> rock_detected(rocks.size(), false);
  for (const auto& cells : components) {
    bool correct = false, small = false;
    for (std::size_t i = 0; i < rocks.size(); ++i) {
      if (!hits(cells, rocks[i])) continue;
      if (rocks[i].height_m > e.height_threshold_m) {
        correct = true;
        rock_detected[i] = true;
      } else {
        small = true;
      }
    }
    e.correct_obstacles += correct;
    e.false_positives_on_small_rocks += !correct && small;
    if (correct || cells.empty()) continue;
    HazardEvaluation::FalsePositive fp;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (const auto& p : cells) sum += p;
    const Eigen::Vector2d centroid = sum / static_cast<double>(cells.size());
    fp.x_m = centroid.x();
    fp.y_m = centroid.y();
    fp.cells = static_cast<int>(cells.size());
    fp.nearest_rock_m = std::numeric_limits<double>::infinity();
    for (const HazardRock& r : rocks) {
      const double d = (r.xy - centroid).norm() - r.radius_m;
      if (d < fp.nearest_rock_m) {
        fp.nearest_rock_m = d;
        fp.nearest_rock_height_m = r.height_m;
      }
    }
    e.false_positive_obstacles.push_back(fp);
  }
  e.false_positives = e.obstacles - e.correct_obstacles;
  const double h = e.height_threshold_m;
  e.recall_by_height = MakeRecallBins({h, h + 0.05, h + 0.15});
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const HazardRock& r = rocks[truth[k]];
    CountRecall(e.recall_by_height, r.height_m, rock_detected[truth[k]]);
    if (rock_detected[truth[k]]) {
      ++e.detected_rocks;
      continue;
    }
    if (closest[k] <= options.near_range_m) ++e.missed_within_5m;
    e.misses.push_back({r.id, r.xy.x(), r.xy.y(), r.height_m, closest[k]});
  }
  e.precision = e.obstacles > 0 ? static_cast<double>(e.correct_obstacles) / e.obstacles : 0;
  e.recall = e.truth_rocks > 0 ? static_cast<double>(e.detected_rocks) / e.truth_rocks : 0;
  e.f_beta = FBeta(e.precision, e.recall, options.beta);
  e.strict = {.tp = e.detected_rocks, .fp = e.false_positives, .fn = e.truth_rocks - e.detected_rocks, .dont_care = 0,
              .precision = e.precision, .recall = e.recall, .f_beta = e.f_beta, .missed_within_5m = e.missed_within_5m};
  e.dont_care_m = options.dont_care_m;
  e.object = ScoreObjects(run, rocks, components, e.height_threshold_m, options);

  // Per-frame candidates: range of correct hazard detections, height error on truth rocks.
  std::vector<double> height_errors;
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    const store::HazardFrameRecord& frame = run.frames[k];
    const Eigen::Vector2d camera = (run.T_site_body[k] * run.rig.T_body_left).translation().head<2>();
    for (const store::HazardCandidateRecord& c : frame.candidates) {
      const Eigen::Vector2d p(c.x_m, c.y_m);
      const HazardRock* best = nullptr;
      for (const HazardRock& r : rocks) {
        if (r.height_m > e.height_threshold_m && (p - r.xy).norm() <= r.radius_m + options.match_tolerance_m &&
            (best == nullptr || (p - r.xy).norm() < (p - best->xy).norm())) {
          best = &r;
        }
      }
      if (best == nullptr) continue;
      height_errors.push_back(std::abs(c.height_m - best->height_m));
      // Only detections inside the frame's triangle reach the grid (section 2.3).
      if (c.height_m > e.height_threshold_m && hazard::OccupancyGrid::InFieldOfView(fovs[k], p)) {
        e.range_m = std::max(e.range_m, (p - camera).norm());
      }
    }
  }
  e.height_samples = static_cast<int>(height_errors.size());
  if (!height_errors.empty()) {
    e.height_error_m = MedianInPlace(height_errors);
  }
  return e;
}

}  // namespace rovernav::eval
