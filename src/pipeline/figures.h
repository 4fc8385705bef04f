#pragma once
// The figures of stored results, built with src/plot: the trajectory over the orbital tile, position
// error against distance, tie residuals and the hazard map. `eval vo --plot`, `eval localize --plot`,
// `export costmap` and `rovernav report` draw through these, so a figure looks the same everywhere.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hazard/occupancy_grid.h"
#include "pipeline/localize_geo.h"
#include "plot/figure.h"
#include "store/records.h"

namespace rovernav::pipeline {

// Site-frame (x east, y north) tracks of one traverse; an empty track is not drawn.
struct TrajectoryTracks {
  std::vector<Eigen::Vector2d> truth, prior, vo, localized;
  std::vector<Eigen::Matrix2d> localized_covariance;  // m^2, one per localized pose
  std::string vo_label = "visual odometry";
  std::string prior_label = "prior (wheel odometry)";
};

struct TrajectoryFigureOptions {
  std::string title = "Trajectory";
  std::optional<plot::Raster> underlay;  // the orthoimage under the tracks
  std::string note;                      // e.g. why there is no orthoimage, or "not localized: ..."
  double ellipse_sigma = 3;
  int max_ellipses = 40;                 // every n-th pose gets one
  int width_px = 1100, height_px = 760;
};

// min x, min y, max x, max y of every track, with a margin of 8 % of the span and at least margin_m.
Eigen::Vector4d TrackBounds(const TrajectoryTracks& tracks, double margin_m);

// The tile's image over a site-frame rectangle (min x, min y, max x, max y), north up, at most
// max_px on a side; nullopt with the reason in *why when the tile cannot be read.
std::optional<plot::Raster> TileUnderlay(const GeoContext& geo, const store::TileRecord& tile,
                                         const Eigen::Vector4d& bounds, int max_px, std::string* why);

// Truth wide and black underneath, the prior dashed on top of it, VO and localized above; the
// localized poses' ellipses (enlarged by a stated factor when they would be under 3 px).
plot::Figure TrajectoryFigure(const TrajectoryTracks& tracks, const TrajectoryFigureOptions& options);

// Horizontal position error against distance travelled (along the truth), per source.
struct ErrorSeries {
  std::string label;
  plot::Colour colour;
  std::vector<double> distance_m, error_m;
};
plot::Figure PositionErrorFigure(const std::vector<ErrorSeries>& series, const std::string& title);

// Landmark-to-ROI tie residuals (east, north) in metres, with their RMS circle.
plot::Figure TieResidualFigure(const std::vector<Eigen::Vector2d>& residuals_en_m, const std::string& title);

// The occupancy grid's observed cells as free / occupied / obstacle / not observed, with the rover's
// path over it.
plot::Figure HazardMapFigure(const hazard::OccupancyGrid& grid, const std::vector<Eigen::Vector2d>& rover_path,
                             const std::string& title);
// The grid's classes as a raster over its observed cells' bounding box (plus margin_cells).
plot::Raster HazardRaster(const hazard::OccupancyGrid& grid, int margin_cells);
// Legend entries of HazardRaster's classes.
void AddHazardLegend(plot::Axes& axes, const hazard::OccupancyGrid& grid);

// `eval rock-masks --overlay-dir`: one image with the ROIs classified rock tinted, the truth mask's
// outline and the outlines grown from the rock ROIs (CV_8U masks, non-zero inside), pixel axes.
plot::Figure RockMaskOverlayFigure(const cv::Mat& bgr8, const cv::Mat& rock8, const cv::Mat& truth8,
                                   const cv::Mat& outline8, const std::string& title);

}  // namespace rovernav::pipeline
