#include "hazard/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace rovernav::hazard {
namespace {

constexpr double kMinProbability = 1e-6;  // keeps Eq. 8 finite for c = 1 or c_nd = 0

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

bool OccupancyGrid::InFieldOfView(const std::vector<Eigen::Vector2d>& t, const Eigen::Vector2d& p) {
  const double d0 = Cross(t[1] - t[0], p - t[0]);
  const double d1 = Cross(t[2] - t[1], p - t[1]);
  const double d2 = Cross(t[0] - t[2], p - t[2]);
  return (d0 >= 0 && d1 >= 0 && d2 >= 0) || (d0 <= 0 && d1 <= 0 && d2 <= 0);
}

double LogOddsOf(double probability) {
  const double p = std::clamp(probability, kMinProbability, 1 - kMinProbability);
  return std::log(p / (1 - p));  // Eq. 8
}

double ProbabilityOf(double log_odds) { return 1.0 / (1.0 + std::exp(-log_odds)); }

std::string GridOptions::Validate() const {
  if (!(resolution_m > 0) || !std::isfinite(resolution_m)) return "resolution_m must be > 0";
  if (!origin_xy_m.allFinite()) return "origin_xy_m must be finite";
  if (width_cells < 1 || height_cells < 1) return "width_cells and height_cells must be >= 1";
  if (static_cast<double>(width_cells) * height_cells > 1e8) return "grid larger than 1e8 cells";
  if (!(height_threshold_m >= 0)) return "height_threshold_m must be >= 0";
  if (!(height_sigma_m >= 0)) return "height_sigma_m must be >= 0";
  if (!(std::abs(height_bias_m) <= 1)) return "height_bias_m must be within [-1, 1] m";
  if (!(c_nd >= 0 && c_nd <= 0.5)) return "c_nd must be in [0, 0.5]";
  if (!(prior_probability > 0 && prior_probability < 1)) return "prior_probability must be in (0, 1)";
  if (!(occupancy_threshold > 0 && occupancy_threshold < 1)) return "occupancy_threshold must be in (0, 1)";
  if (min_obstacle_cells < 1) return "min_obstacle_cells must be >= 1";
  if (!(fov_depth_m > 0)) return "fov_depth_m must be > 0";
  if (!(min_footprint_radius_m >= 0 && max_footprint_radius_m >= min_footprint_radius_m))
    return "need 0 <= min_footprint_radius_m <= max_footprint_radius_m";
  if (!(max_abs_log_odds > 0)) return "max_abs_log_odds must be > 0";
  return {};
}

OccupancyGrid::OccupancyGrid(const GridOptions& options) : options_(options) {
  if (const std::string e = options.Validate(); !e.empty()) throw InputError("occupancy grid options: " + e);
  log_odds_ = cv::Mat(options.height_cells, options.width_cells, CV_64F, cv::Scalar(LogOddsOf(options.prior_probability)));
  observed_ = cv::Mat::zeros(options.height_cells, options.width_cells, CV_8U);
}

bool OccupancyGrid::CellOf(const Eigen::Vector2d& xy_m, GridCell* cell) const {
  const Eigen::Vector2d local = (xy_m - options_.origin_xy_m) / options_.resolution_m;
  if (!local.allFinite()) return false;
  const int ix = static_cast<int>(std::floor(local.x())), iy = static_cast<int>(std::floor(local.y()));
  if (!Contains(ix, iy)) return false;
  *cell = {ix, iy};
  return true;
}

Eigen::Vector2d OccupancyGrid::CellCenter(int ix, int iy) const {
  return options_.origin_xy_m + options_.resolution_m * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

double OccupancyGrid::Probability(int ix, int iy) const { return ProbabilityOf(LogOdds(ix, iy)); }

std::vector<Eigen::Vector2d> OccupancyGrid::FieldOfView(const Rigid3d& T_site_body, const StereoRig& rig,
                                                        double depth_m) {
  const Rigid3d T_site_left = T_site_body * rig.T_body_left;
  const Eigen::Matrix3d& R_site_left = T_site_left.linear();
  const Eigen::Vector2d apex = T_site_left.translation().head<2>();
  const Eigen::Vector2d forward_raw = (R_site_left * Eigen::Vector3d::UnitZ()).head<2>();
  if (forward_raw.norm() < 1e-6) return {apex, apex, apex};  // looking straight down: no triangle
  const Eigen::Vector2d forward = forward_raw.normalized();
  // Each side of the triangle is where the plane through the camera centre and the image's outer
  // column edge (u = -0.5 or width - 0.5) meets the horizontal plane. A pitched camera's columns
  // lean, so this is narrower than depth x tan(hfov / 2) (by cos(pitch)): the triangle of a
  // level camera put 0.3 m of ground at each far corner (10 m, 20 degrees down) outside the image.
  // On ground below the camera the triangle lies inside the image.
  auto far_corner = [&](double u_edge_px) {
    const double k = (u_edge_px - rig.left.cx) / rig.left.fx;  // x / z on the edge column
    const Eigen::Vector3d normal = R_site_left * Eigen::Vector3d(-1, 0, k);  // of the column's plane
    Eigen::Vector2d along = normal.cross(Eigen::Vector3d::UnitZ()).head<2>();
    const double ahead = along.dot(forward);
    if (std::abs(ahead) < 1e-9) return Eigen::Vector2d(apex + depth_m * forward);
    along /= ahead;  // unit forward component
    return Eigen::Vector2d(apex + depth_m * along);
  };
  return {apex, far_corner(-0.5), far_corner(rig.left.width - 0.5)};
}

cv::Rect OccupancyGrid::FieldOfViewCells(const Rigid3d& T_site_body, const StereoRig& rig) const {
  const std::vector<Eigen::Vector2d> fov = FieldOfView(T_site_body, rig, options_.fov_depth_m);
  const Eigen::Vector2d lo = fov[0].cwiseMin(fov[1]).cwiseMin(fov[2]);
  const Eigen::Vector2d hi = fov[0].cwiseMax(fov[1]).cwiseMax(fov[2]);
  const double r = options_.resolution_m;
  const int ix0 = std::max(0, static_cast<int>(std::floor((lo.x() - options_.origin_xy_m.x()) / r)));
  const int iy0 = std::max(0, static_cast<int>(std::floor((lo.y() - options_.origin_xy_m.y()) / r)));
  const int ix1 = std::min(width() - 1, static_cast<int>(std::floor((hi.x() - options_.origin_xy_m.x()) / r)));
  const int iy1 = std::min(height() - 1, static_cast<int>(std::floor((hi.y() - options_.origin_xy_m.y()) / r)));
  if (ix1 < ix0 || iy1 < iy0) return {};
  return {ix0, iy0, ix1 - ix0 + 1, iy1 - iy0 + 1};
}

cv::Mat OccupancyGrid::CropLogOdds(const cv::Rect& cells) const {
  if ((cells & cv::Rect(0, 0, width(), height())) != cells) throw InputError("grid crop outside the grid");
  cv::Mat crop(cells.size(), CV_32F);
  for (int r = 0; r < cells.height; ++r) {
    for (int c = 0; c < cells.width; ++c) {
      const int ix = cells.x + c, iy = cells.y + r;
      crop.at<float>(r, c) = Observed(ix, iy) ? static_cast<float>(LogOdds(ix, iy)) : std::nanf("");
    }
  }
  return crop;
}

void OccupancyGrid::OverlayLogOdds(const cv::Rect& cells, const cv::Mat& log_odds) {
  if ((cells & cv::Rect(0, 0, width(), height())) != cells) throw InputError("grid crop outside the grid");
  if (log_odds.type() != CV_32F || log_odds.size() != cells.size()) {
    throw InputError("grid crop: not CV_32F of the crop's size");
  }
  for (int r = 0; r < cells.height; ++r) {
    for (int c = 0; c < cells.width; ++c) {
      const float l = log_odds.at<float>(r, c);
      if (std::isnan(l)) continue;
      log_odds_.at<double>(cells.y + r, cells.x + c) = l;
      observed_.at<std::uint8_t>(cells.y + r, cells.x + c) = 1;
    }
  }
}

GridUpdate OccupancyGrid::Update(const FrameDetections& detections, const Rigid3d& T_site_body,
                                 const StereoRig& rig) {
  GridUpdate summary;
  const std::vector<Eigen::Vector2d> fov = FieldOfView(T_site_body, rig, options_.fov_depth_m);
  const cv::Rect box = FieldOfViewCells(T_site_body, rig);
  if (box.empty()) {
    summary.candidates_outside_fov = static_cast<int>(detections.candidates.size());
    return summary;
  }
  const double r = options_.resolution_m;
  const int ix0 = box.x, iy0 = box.y, ix1 = box.x + box.width - 1, iy1 = box.y + box.height - 1;
  // Sensor model p(m_i | z_t, x_t) over the triangle's bounding box; -1 = outside the triangle.
  cv::Mat sensor(iy1 - iy0 + 1, ix1 - ix0 + 1, CV_64F, cv::Scalar(-1));
  cv::Mat kind(sensor.size(), CV_8U, cv::Scalar(0));  // 0 none, 1 Eq. 10, 2 Eq. 11, 3 Eq. 12
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      if (InFieldOfView(fov, CellCenter(ix, iy))) {
        sensor.at<double>(iy - iy0, ix - ix0) = options_.c_nd;  // Eq. 12
        kind.at<std::uint8_t>(iy - iy0, ix - ix0) = 3;
      }
    }
  }
  for (const ObstacleCandidate& c : detections.candidates) {
    GridCell center;
    if (!CellOf(c.position_site.head<2>(), &center) || center.ix < ix0 || center.ix > ix1 || center.iy < iy0 ||
        center.iy > iy1 || kind.at<std::uint8_t>(center.iy - iy0, center.ix - ix0) == 0) {
      ++summary.candidates_outside_fov;
      continue;
    }
    // Eq. 10 / Eq. 11, softened near the threshold by the height's error (not in the paper: a rock
    // 2 cm above H measured 1 cm below it would otherwise vote free with the full confidence),
    // after the detector's known low bias is added back.
    const double above_m = c.height_m + options_.height_bias_m - options_.height_threshold_m;
    const double side = options_.height_sigma_m > 0 ? std::erf(above_m / (std::sqrt(2.0) * options_.height_sigma_m))
                                                    : (above_m > 0 ? 1.0 : -1.0);
    const bool hazard = side > 0;
    const double p = (1 + std::clamp(c.c_h, 0.0, 1.0) * side) / 2;
    const double radius = std::clamp(c.radius_m, options_.min_footprint_radius_m, options_.max_footprint_radius_m);
    const int reach = static_cast<int>(std::ceil(radius / r));
    for (int iy = std::max(iy0, center.iy - reach); iy <= std::min(iy1, center.iy + reach); ++iy) {
      for (int ix = std::max(ix0, center.ix - reach); ix <= std::min(ix1, center.ix + reach); ++ix) {
        std::uint8_t& k = kind.at<std::uint8_t>(iy - iy0, ix - ix0);
        if (k == 0) continue;
        if (ix != center.ix || iy != center.iy) {
          if ((CellCenter(ix, iy) - c.position_site.head<2>()).norm() > radius) continue;
        }
        double& s = sensor.at<double>(iy - iy0, ix - ix0);
        // Several detections on one cell: a hazard wins over a low one; among equals the strongest.
        if (hazard) {
          if (k != 1 || p > s) s = p;
          k = 1;
        } else if (k == 3 || (k == 2 && p < s)) {
          s = p;
          k = 2;
        }
      }
    }
  }
  const double prior = LogOddsOf(options_.prior_probability);
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      const std::uint8_t k = kind.at<std::uint8_t>(iy - iy0, ix - ix0);
      if (k == 0) continue;
      double& l = log_odds_.at<double>(iy, ix);
      // Rounded to float: the store keeps float32 log-odds (CropLogOdds), so the grid a resumed run
      // rebuilds from them (OverlayLogOdds) is bit for bit the grid of an uninterrupted run.
      l = static_cast<float>(
          std::clamp(LogOddsOf(sensor.at<double>(iy - iy0, ix - ix0)) + l - prior,  // Eq. 13
                     -options_.max_abs_log_odds, options_.max_abs_log_odds));
      observed_.at<std::uint8_t>(iy, ix) = 1;
      ++summary.cells_in_fov;
      if (k == 1) ++summary.cells_obstacle;
      if (k == 2) ++summary.cells_free_detection;
      if (k == 3) ++summary.cells_no_detection;
    }
  }
  return summary;
}

cv::Mat OccupancyGrid::ObstacleMask() const {
  const cv::Mat above = log_odds_ > LogOddsOf(options_.occupancy_threshold);
  cv::Mat mask = above / 255;
  if (options_.min_obstacle_cells <= 1) return mask;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(above, labels, stats, centroids, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  for (int c = 1; c < n; ++c) keep[static_cast<std::size_t>(c)] = stats.at<int>(c, cv::CC_STAT_AREA) >= options_.min_obstacle_cells;
  for (int iy = 0; iy < mask.rows; ++iy) {
    const int* l = labels.ptr<int>(iy);
    std::uint8_t* m = mask.ptr<std::uint8_t>(iy);
    for (int ix = 0; ix < mask.cols; ++ix) m[ix] = keep[static_cast<std::size_t>(l[ix])];
  }
  return mask;
}

std::vector<GridCell> OccupancyGrid::ObstacleCells() const {
  std::vector<GridCell> cells;
  const cv::Mat mask = ObstacleMask();
  for (int iy = 0; iy < height(); ++iy) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(iy);
    for (int ix = 0; ix < width(); ++ix) {
      if (row[ix]) cells.push_back({ix, iy});
    }
  }
  return cells;
}

cv::Mat OccupancyGrid::ToProbabilityImage() const {
  cv::Mat image(height(), width(), CV_8U);
  for (int iy = 0; iy < height(); ++iy) {
    std::uint8_t* row = image.ptr<std::uint8_t>(height() - 1 - iy);  // north up
    for (int ix = 0; ix < width(); ++ix) {
      row[ix] = Observed(ix, iy) ? static_cast<std::uint8_t>(std::lround(254 * Probability(ix, iy))) : 205;
    }
  }
  return image;
}

cv::Mat OccupancyGrid::ToMapServerImage(double free_threshold) const {
  return ToMapServerImage(ObstacleMask(), free_threshold);
}

cv::Mat OccupancyGrid::ToMapServerImage(const cv::Mat& obstacle, double free_threshold) const {
  CV_Assert(obstacle.type() == CV_8U && obstacle.rows == height() && obstacle.cols == width());
  cv::Mat image(height(), width(), CV_8U);
  for (int iy = 0; iy < height(); ++iy) {
    std::uint8_t* row = image.ptr<std::uint8_t>(height() - 1 - iy);
    for (int ix = 0; ix < width(); ++ix) {
      const double p = Probability(ix, iy);
      row[ix] = !Observed(ix, iy)                    ? 205
                : obstacle.at<std::uint8_t>(iy, ix) ? 0
                : p < free_threshold                 ? 254
                                                     : 205;
    }
  }
  return image;
}

}  // namespace rovernav::hazard
