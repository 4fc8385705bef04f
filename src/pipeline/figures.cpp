#include "pipeline/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "io/orbital_image.h"
#include "io/raster.h"
#include "pipeline/roi_stage.h"

namespace rovernav::pipeline {
namespace {

std::vector<double> Xs(const std::vector<Eigen::Vector2d>& p) {
  std::vector<double> x;
  for (const auto& q : p) x.push_back(q.x());
  return x;
}
std::vector<double> Ys(const std::vector<Eigen::Vector2d>& p) {
  std::vector<double> y;
  for (const auto& q : p) y.push_back(q.y());
  return y;
}

plot::Raster ToRaster(const cv::Mat& bgr_or_grey) {
  plot::Raster r;
  r.width = bgr_or_grey.cols;
  r.height = bgr_or_grey.rows;
  r.rgb.resize(static_cast<std::size_t>(r.width) * r.height * 3);
  for (int row = 0; row < r.height; ++row) {
    for (int col = 0; col < r.width; ++col) {
      std::uint8_t* out = &r.rgb[(static_cast<std::size_t>(row) * r.width + col) * 3];
      if (bgr_or_grey.channels() == 1) {
        out[0] = out[1] = out[2] = bgr_or_grey.at<std::uint8_t>(row, col);
      } else {
        const cv::Vec3b p = bgr_or_grey.at<cv::Vec3b>(row, col);
        out[0] = p[2];
        out[1] = p[1];
        out[2] = p[0];
      }
    }
  }
  return r;
}

// Hazard classes: colours of the raster and its legend.
const cv::Vec3b kNotObserved{200, 200, 200}, kFree{248, 248, 244}, kOccupied{150, 200, 250}, kObstacle{0, 94, 213};

}  // namespace

Eigen::Vector4d TrackBounds(const TrajectoryTracks& tracks, double margin_m) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const auto* track : {&tracks.truth, &tracks.prior, &tracks.vo, &tracks.localized}) {
    for (const auto& p : *track) {
      if (!p.allFinite()) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (!lo.allFinite()) return {-1, -1, 1, 1};
  const double margin = std::max(margin_m, 0.08 * (hi - lo).maxCoeff());
  return {lo.x() - margin, lo.y() - margin, hi.x() + margin, hi.y() + margin};
}

std::optional<plot::Raster> TileUnderlay(const GeoContext& geo, const store::TileRecord& tile, const Eigen::Vector4d& b,
                                         int max_px, std::string* why) {
  cv::Mat image8;
  try {
    image8 = io::OrbitalImage8(io::ReadRasterPixels(tile.path, tile.band_count >= 3));
  } catch (const Error& e) {
    if (why != nullptr) *why = std::string("no orthoimage behind it: ") + e.what();
    return std::nullopt;
  }
  const double dx = b[2] - b[0], dy = b[3] - b[1];
  // At most max_px, and no finer than a quarter of a tile pixel.
  const double native = std::max(dx, dy) / std::max(tile.pixel_scale_m, 1e-6);
  const double long_side = std::clamp(4 * native, 16.0, static_cast<double>(max_px));
  const int w = std::max(1, static_cast<int>(std::lround(long_side * dx / std::max(dx, dy))));
  const int h = std::max(1, static_cast<int>(std::lround(long_side * dy / std::max(dx, dy))));
  const Eigen::Vector2d p0 = geo.MapToPixel({b[0], b[3], 0}), p1 = geo.MapToPixel({b[2], b[3], 0}),
                        p2 = geo.MapToPixel({b[0], b[1], 0});
  // Output pixel (col, row) -> tile pixel, affine over a rectangle this small. Both are indexed by
  // their centres (cv::warpAffine's and GeoContext::MapToPixel's convention): output pixel (0, 0)
  // is centred half an output pixel inside the corner p0.
  const Eigen::Vector2d per_col = (p1 - p0) / w, per_row = (p2 - p0) / h;
  const Eigen::Vector2d origin = p0 + 0.5 * (per_col + per_row);
  const cv::Mat to_tile = (cv::Mat_<double>(2, 3) << per_col.x(), per_row.x(), origin.x(), per_col.y(), per_row.y(),
                           origin.y());
  cv::Mat warped;
  cv::warpAffine(image8, warped, to_tile, cv::Size(w, h), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 cv::Scalar::all(255));
  plot::Raster r = ToRaster(warped);
  r.x_min = b[0];
  r.y_min = b[1];
  r.x_max = b[2];
  r.y_max = b[3];
  return r;
}

plot::Figure TrajectoryFigure(const TrajectoryTracks& t, const TrajectoryFigureOptions& o) {
  plot::Figure figure(o.width_px, o.height_px);
  plot::Axes& ax = figure.AddAxes();
  ax.SetTitle(o.title).SetXLabel("east (m, site frame)").SetYLabel("north (m, site frame)").SetMap();
  const bool imagery = o.underlay.has_value();
  if (imagery) ax.Image(*o.underlay);
  ax.Line(Xs(t.truth), Ys(t.truth), {.colour = plot::kBlack, .width_px = 5, .halo = imagery}, "truth");
  // Only the truth has a white halo: a halo on the lines above would hide the truth under them.
  ax.Line(Xs(t.prior), Ys(t.prior), {.colour = plot::kOrange, .width_px = 2.5, .dash_px = {9, 5}}, t.prior_label);
  ax.Line(Xs(t.vo), Ys(t.vo), {.colour = plot::kSkyBlue, .width_px = 2.5}, t.vo_label);
  ax.Line(Xs(t.localized), Ys(t.localized), {.colour = plot::kVermillion, .width_px = 2.5}, "localized");
  std::string note = o.note;
  if (!t.localized.empty() && t.localized_covariance.size() == t.localized.size()) {
    std::vector<Eigen::Vector2d> centres;
    std::vector<Eigen::Matrix2d> covariances;
    const std::size_t step = std::max<std::size_t>(1, t.localized.size() / std::max(1, o.max_ellipses));
    double largest_m = 0;
    for (std::size_t k = 0; k < t.localized.size(); k += step) {
      centres.push_back(t.localized[k]);
      covariances.push_back(t.localized_covariance[k]);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(t.localized_covariance[k]);
      largest_m = std::max(largest_m, o.ellipse_sigma * std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff())));
    }
    // Enlarged by a round factor when the largest would be under ~3 px of the plot.
    const Eigen::Vector4d b = TrackBounds(t, 0.5);
    const double metres_per_px = std::max(b[2] - b[0], b[3] - b[1]) / (0.8 * std::min(o.width_px, o.height_px));
    double factor = 1;
    while (largest_m * factor < 3 * metres_per_px && factor < 1e4) factor *= 10;
    for (auto& c : covariances) c *= factor * factor;
    char label[96];
    if (factor > 1) {
      std::snprintf(label, sizeof label, "%.0f-sigma ellipses, x%.0f", o.ellipse_sigma, factor);
    } else {
      std::snprintf(label, sizeof label, "%.0f-sigma ellipses", o.ellipse_sigma);
    }
    ax.Ellipses(centres, covariances, o.ellipse_sigma, {.colour = plot::kPurple, .width_px = 1.5}, label);
    char text[96];
    std::snprintf(text, sizeof text, "largest %.0f-sigma semi-axis %.3g m", o.ellipse_sigma, largest_m);
    note += (note.empty() ? "" : "; ") + std::string(text);
  }
  const std::vector<Eigen::Vector2d>& first = !t.truth.empty() ? t.truth : (!t.vo.empty() ? t.vo : t.prior);
  if (!first.empty()) {
    ax.Points({first.front().x()}, {first.front().y()},
              {.colour = plot::kBlack, .marker = plot::Marker::kSquare, .marker_px = 10}, "start");
  }
  ax.SetNote(note);
  ax.SetEmptyMessage("no poses stored for this traverse");
  return figure;
}

plot::Figure PositionErrorFigure(const std::vector<ErrorSeries>& series, const std::string& title) {
  plot::Figure figure(1100, 520);
  plot::Axes& ax = figure.AddAxes();
  ax.SetTitle(title).SetXLabel("distance travelled (m, along the truth)").SetYLabel("horizontal position error (m)");
  for (const ErrorSeries& s : series) {
    ax.Line(s.distance_m, s.error_m, {.colour = s.colour, .width_px = 2.5}, s.label);
    ax.Points(s.distance_m, s.error_m, {.colour = s.colour, .marker_px = 6});
  }
  ax.SetEmptyMessage("no poses with a truth to compare");
  return figure;
}

plot::Figure TieResidualFigure(const std::vector<Eigen::Vector2d>& r, const std::string& title) {
  plot::Figure figure(640, 600);
  plot::Axes& ax = figure.AddAxes();
  ax.SetTitle(title).SetXLabel("east residual (m)").SetYLabel("north residual (m)");
  double sum2 = 0, extent = 0.05;
  for (const auto& v : r) {
    sum2 += v.squaredNorm();
    extent = std::max(extent, v.cwiseAbs().maxCoeff());
  }
  extent *= 1.15;
  ax.SetXLimits(-extent, extent).SetYLimits(-extent, extent);
  ax.Line({-extent, extent}, {0, 0}, {.colour = plot::kGrey, .width_px = 1});
  ax.Line({0, 0}, {-extent, extent}, {.colour = plot::kGrey, .width_px = 1});
  if (!r.empty()) {
    const double rms = std::sqrt(sum2 / static_cast<double>(r.size()));
    char label[64];
    std::snprintf(label, sizeof label, "RMS radius %.3g m", rms);
    ax.Ellipses({Eigen::Vector2d::Zero()}, {Eigen::Matrix2d::Identity() * rms * rms}, 1,
                {.colour = plot::kOrange, .width_px = 2, .dash_px = {6, 4}}, label);
  }
  ax.Points(Xs(r), Ys(r), {.colour = plot::kBlue, .marker_px = 9}, "tie (landmark - orbital ROI)");
  ax.SetEmptyMessage("no ties");
  return figure;
}

plot::Raster HazardRaster(const hazard::OccupancyGrid& grid, int margin_cells) {
  int x0 = grid.width(), y0 = grid.height(), x1 = -1, y1 = -1;
  for (int iy = 0; iy < grid.height(); ++iy)
    for (int ix = 0; ix < grid.width(); ++ix)
      if (grid.Observed(ix, iy)) {
        x0 = std::min(x0, ix);
        x1 = std::max(x1, ix);
        y0 = std::min(y0, iy);
        y1 = std::max(y1, iy);
      }
  if (x1 < 0) {
    x0 = y0 = 0;
    x1 = grid.width() - 1;
    y1 = grid.height() - 1;
  }
  x0 = std::max(0, x0 - margin_cells);
  y0 = std::max(0, y0 - margin_cells);
  x1 = std::min(grid.width() - 1, x1 + margin_cells);
  y1 = std::min(grid.height() - 1, y1 + margin_cells);
  const cv::Mat obstacles = grid.ObstacleMask();
  cv::Mat bgr(y1 - y0 + 1, x1 - x0 + 1, CV_8UC3);
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      cv::Vec3b c = kNotObserved;
      if (obstacles.at<std::uint8_t>(iy, ix)) {
        c = kObstacle;
      } else if (grid.Observed(ix, iy)) {
        c = grid.Probability(ix, iy) > grid.options().occupancy_threshold ? kOccupied : kFree;
      }
      bgr.at<cv::Vec3b>(y1 - iy, ix - x0) = c;  // row 0 = north
    }
  }
  plot::Raster r = ToRaster(bgr);
  r.smooth = false;
  r.x_min = grid.origin_xy_m().x() + x0 * grid.resolution_m();
  r.x_max = grid.origin_xy_m().x() + (x1 + 1) * grid.resolution_m();
  r.y_min = grid.origin_xy_m().y() + y0 * grid.resolution_m();
  r.y_max = grid.origin_xy_m().y() + (y1 + 1) * grid.resolution_m();
  return r;
}

void AddHazardLegend(plot::Axes& axes, const hazard::OccupancyGrid& grid) {
  // Only the classes the grid holds: a legend lists what is drawn.
  const cv::Mat obstacles = grid.ObstacleMask();
  bool present[4] = {false, false, false, false};  // free, occupied, obstacle, not observed
  for (int iy = 0; iy < grid.height(); ++iy)
    for (int ix = 0; ix < grid.width(); ++ix) {
      if (obstacles.at<std::uint8_t>(iy, ix)) {
        present[2] = true;
      } else if (!grid.Observed(ix, iy)) {
        present[3] = true;
      } else {
        present[grid.Probability(ix, iy) > grid.options().occupancy_threshold ? 1 : 0] = true;
      }
    }
  auto colour = [](const cv::Vec3b& c) { return plot::Rgb(c[2], c[1], c[0]); };
  char occupied[96], obstacle[96];
  std::snprintf(occupied, sizeof occupied, "p > %.2g, group too small", grid.options().occupancy_threshold);
  std::snprintf(obstacle, sizeof obstacle, "obstacle (p > %.2g, >= %d cells)", grid.options().occupancy_threshold,
                grid.options().min_obstacle_cells);
  if (present[0]) axes.LegendPatch(colour(kFree), "observed free");
  if (present[1]) axes.LegendPatch(colour(kOccupied), occupied);
  if (present[2]) axes.LegendPatch(colour(kObstacle), obstacle);
  if (present[3]) axes.LegendPatch(colour(kNotObserved), "not observed");
}

plot::Figure HazardMapFigure(const hazard::OccupancyGrid& grid, const std::vector<Eigen::Vector2d>& rover_path,
                             const std::string& title) {
  plot::Figure figure(1100, 760);
  plot::Axes& ax = figure.AddAxes();
  ax.SetTitle(title).SetXLabel("east (m, site frame)").SetYLabel("north (m, site frame)").SetMap();
  const plot::Raster raster = HazardRaster(grid, 4);
  ax.Image(raster);
  AddHazardLegend(ax, grid);
  ax.Line(Xs(rover_path), Ys(rover_path), {.colour = plot::kBlue, .width_px = 2.5, .halo = true}, "rover path (hazard poses)");
  if (!rover_path.empty()) {
    ax.Points({rover_path.back().x()}, {rover_path.back().y()},
              {.colour = plot::kBlue, .marker = plot::Marker::kTriangle, .marker_px = 12}, "last hazard frame");
  }
  ax.SetXLimits(raster.x_min, raster.x_max).SetYLimits(raster.y_min, raster.y_max);
  char note[96];
  std::snprintf(note, sizeof note, "grid cells %.0f cm", 100 * grid.resolution_m());
  ax.SetNote(note);
  return figure;
}

namespace {

// The outer contours of a mask as closed polylines through pixel centres, NaN between them.
void AddContours(const cv::Mat& mask8, std::vector<double>* x, std::vector<double>* y) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask8.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  for (const auto& contour : contours) {
    for (std::size_t i = 0; i <= contour.size(); ++i) {
      const cv::Point& p = contour[i % contour.size()];
      x->push_back(p.x + 0.5);
      y->push_back(p.y + 0.5);
    }
    x->push_back(NAN);
    y->push_back(NAN);
  }
}

}  // namespace

plot::Figure RockMaskOverlayFigure(const cv::Mat& bgr8, const cv::Mat& rock8, const cv::Mat& truth8,
                                   const cv::Mat& outline8, const std::string& title) {
  CV_Assert(bgr8.type() == CV_8UC3 && rock8.type() == CV_8U && truth8.type() == CV_8U && outline8.type() == CV_8U);
  // The rock ROIs' pixels blended half-way to vermillion, so the rock under them stays visible.
  const plot::Colour tint = plot::kVermillion;
  cv::Mat tinted = bgr8.clone();
  for (int row = 0; row < tinted.rows; ++row)
    for (int col = 0; col < tinted.cols; ++col)
      if (rock8.at<std::uint8_t>(row, col)) {
        cv::Vec3b& p = tinted.at<cv::Vec3b>(row, col);
        p = cv::Vec3b(cv::saturate_cast<std::uint8_t>(p[0] / 2 + 127.5 * tint.b),
                      cv::saturate_cast<std::uint8_t>(p[1] / 2 + 127.5 * tint.g),
                      cv::saturate_cast<std::uint8_t>(p[2] / 2 + 127.5 * tint.r));
      }
  plot::Raster raster = ToRaster(tinted);
  raster.x_max = bgr8.cols;
  raster.y_max = bgr8.rows;
  const double aspect = static_cast<double>(bgr8.rows) / std::max(1, bgr8.cols);
  plot::Figure figure(1000, static_cast<int>(std::clamp(900 * aspect + 190, 420.0, 1400.0)));
  plot::Axes& ax = figure.AddAxes();
  ax.SetTitle(title).SetXLabel("column (px)").SetYLabel("row (px)").SetImageAxes();
  ax.Image(raster).SetXLimits(0, bgr8.cols).SetYLimits(0, bgr8.rows);
  // Its legend swatch: the tint over a mid-grey pixel.
  if (cv::countNonZero(rock8))
    ax.LegendPatch({0.25 + tint.r / 2, 0.25 + tint.g / 2, 0.25 + tint.b / 2}, "ROIs classified rock");
  std::vector<double> x, y;
  AddContours(truth8, &x, &y);
  ax.Line(x, y, {.colour = plot::kYellow, .width_px = 2, .halo = true}, "truth mask outline");
  x.clear();
  y.clear();
  AddContours(outline8, &x, &y);
  ax.Line(x, y, {.colour = plot::kSkyBlue, .width_px = 2, .dash_px = {6, 3}, .halo = true}, "outline grown from the rock ROIs");
  return figure;
}

}  // namespace rovernav::pipeline
