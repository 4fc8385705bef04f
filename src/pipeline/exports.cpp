#include "pipeline/exports.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "geometry/crs.h"
#include "geometry/geodesy.h"
#include "hazard/occupancy_grid.h"
#include "io/geotiff.h"
#include "io/image_decode.h"
#include "pipeline/figures.h"
#include "pipeline/hazard_stage.h"
#include "store/hazard_table.h"
#include "store/map_table.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

SiteFrame SiteOf(const store::SiteRecord& s) {
  return SiteFrame(Ellipsoid{s.body, s.a_m, s.inv_f > 0 ? 1.0 / s.inv_f : 0.0},
                   Geodetic{s.origin_lat_deg, s.origin_lon_deg, s.origin_height_m});
}

void EnsureDirectory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw InputError(dir.string() + ": cannot create the output directory");
}

// A GeoTIFF to write: named .tif or .tiff (GDAL writes a TIFF whatever the name), in a folder that
// exists (a mistyped folder is not created).
void CheckGeoTiffOutPath(const std::string& out_path) {
  const fs::path path = out_path;
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".tif" && extension != ".tiff") {
    throw InputError(out_path + ": not a GeoTIFF name (--out FILE.tif or FILE.tiff)");
  }
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) throw InputError(out_path + ": no such directory " + parent.string());
}

// A rectangle or polygon as a closed line, NaN-separated from the next one.
void AppendOutline(const std::vector<Eigen::Vector2d>& corners, std::vector<double>* x, std::vector<double>* y) {
  for (const auto& c : corners) {
    x->push_back(c.x());
    y->push_back(c.y());
  }
  x->push_back(corners.front().x());
  y->push_back(corners.front().y());
  x->push_back(NAN);
  y->push_back(NAN);
}

// The rover (triangle), its heading and the field-of-view triangle on a map panel.
void DrawRover(plot::Axes& ax, const Rigid3d& T_site_body, const std::vector<Eigen::Vector2d>& fov) {
  std::vector<double> fx, fy;
  AppendOutline(fov, &fx, &fy);
  ax.Line(fx, fy, {.colour = plot::kBlack, .width_px = 1.5, .dash_px = {5, 3}, .halo = true}, "field of view");
  const Eigen::Vector2d rover = T_site_body.translation().head<2>();
  const Eigen::Vector2d heading = (T_site_body.linear() * Eigen::Vector3d::UnitX()).head<2>().normalized();
  ax.Line({rover.x(), rover.x() + 0.8 * heading.x()}, {rover.y(), rover.y() + 0.8 * heading.y()},
          {.colour = plot::kBlue, .width_px = 3, .halo = true}, "rover heading (0.8 m)");
  ax.Points({rover.x()}, {rover.y()}, {.colour = plot::kBlue, .marker = plot::Marker::kCircle, .marker_px = 11}, "rover");
}

// Figure 4 of 001 for the last frame, four titled panels: the left image with the candidate
// boxes, the candidates' confidence c_h, the occupancy probability and the obstacle map, the map
// panels in site metres with a scale bar, the rover and its field of view.
plot::Figure Figure4(const cv::Mat& left_grey, const store::HazardFrameRecord& last, const hazard::OccupancyGrid& grid,
                     const store::RigRecord& rig) {
  plot::Figure figure(1400, 1100, 2, 2);
  figure.SetTitle("Obstacle detection, last frame (001 Figure 4)");
  {
    plot::Axes& ax = figure.AddAxes();
    char title[128];
    std::snprintf(title, sizeof title, "Left image: candidate boxes (%zu)", last.candidates.size());
    ax.SetTitle(title).SetXLabel("column (px)").SetYLabel("row (px)").SetImageAxes();
    plot::Raster image{.width = left_grey.cols, .height = left_grey.rows, .x_min = 0, .x_max = double(left_grey.cols),
                       .y_min = 0, .y_max = double(left_grey.rows)};
    image.rgb.resize(static_cast<std::size_t>(left_grey.total()) * 3);
    for (int r = 0; r < left_grey.rows; ++r)
      for (int c = 0; c < left_grey.cols; ++c)
        for (int k = 0; k < 3; ++k) image.rgb[(static_cast<std::size_t>(r) * left_grey.cols + c) * 3 + k] = left_grey.at<std::uint8_t>(r, c);
    ax.Image(image).SetXLimits(0, left_grey.cols).SetYLimits(0, left_grey.rows);
    std::vector<double> tall_x, tall_y, low_x, low_y;
    for (const auto& c : last.candidates) {
      const double u0 = c.box_u_px, v0 = c.box_v_px, u1 = u0 + c.box_width_px, v1 = v0 + c.box_height_px;
      const bool tall = c.height_m > last.height_threshold_m;
      AppendOutline({{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}}, tall ? &tall_x : &low_x, tall ? &tall_y : &low_y);
    }
    char tall_label[64], low_label[64];
    std::snprintf(tall_label, sizeof tall_label, "taller than %.2f m", last.height_threshold_m);
    std::snprintf(low_label, sizeof low_label, "lower than %.2f m", last.height_threshold_m);
    ax.Line(tall_x, tall_y, {.colour = plot::kVermillion, .width_px = 2, .halo = true}, tall_label);
    ax.Line(low_x, low_y, {.colour = plot::kYellow, .width_px = 2, .halo = true}, low_label);
  }
  const std::vector<Eigen::Vector2d> fov =
      hazard::OccupancyGrid::FieldOfView(last.T_site_body, rig.rig, grid.options().fov_depth_m);
  const plot::Raster classes = HazardRaster(grid, 4);
  auto map_panel = [&](const std::string& title) -> plot::Axes& {
    plot::Axes& ax = figure.AddAxes();
    ax.SetTitle(title).SetXLabel("east (m, site frame)").SetYLabel("north (m, site frame)").SetMap();
    ax.SetXLimits(classes.x_min, classes.x_max).SetYLimits(classes.y_min, classes.y_max);
    return ax;
  };
  {
    plot::Axes& ax = map_panel("Confidence c_h of the frame's candidates");
    struct Bin {
      double lo, hi;
      plot::Colour colour;
      const char* label;
    };
    const Bin bins[] = {{0.7, 1.01, plot::kVermillion, "c_h >= 0.7"}, {0.4, 0.7, plot::kOrange, "0.4 <= c_h < 0.7"},
                        {-1, 0.4, plot::kSkyBlue, "c_h < 0.4"}};
    for (const Bin& b : bins) {
      std::vector<Eigen::Vector2d> centres;
      std::vector<Eigen::Matrix2d> discs;
      for (const auto& c : last.candidates) {
        if (c.c_h < b.lo || c.c_h >= b.hi) continue;
        const double r = std::max(c.radius_m, grid.resolution_m());
        centres.emplace_back(c.x_m, c.y_m);
        discs.push_back(Eigen::Matrix2d::Identity() * r * r);
      }
      ax.Ellipses(centres, discs, 1, {.colour = b.colour, .width_px = 2.5}, b.label);
    }
    DrawRover(ax, last.T_site_body, fov);
    ax.SetEmptyMessage("no candidates in this frame");
    if (last.candidates.empty()) ax.SetNote("no candidate obstacle in this frame");
  }
  {
    plot::Axes& ax = map_panel("Occupancy probability after the frame");
    const double occ = grid.options().occupancy_threshold;
    const struct {
      double lo, hi;
      cv::Vec3b rgb;
      std::string label;
    } bins[] = {{0, 0.2, {240, 249, 232}, "p < 0.2"},
                {0.2, 0.5, {186, 228, 188}, "0.2 <= p < 0.5"},
                {0.5, occ, {253, 204, 138}, "0.5 <= p < " + std::to_string(occ).substr(0, 4)},
                {occ, 1.01, {215, 48, 31}, "p >= " + std::to_string(occ).substr(0, 4)}};
    plot::Raster r = classes;
    bool drawn[5] = {false, false, false, false, false};  // the bins, then not observed: the legend lists these only
    const int x0 = static_cast<int>(std::lround((r.x_min - grid.origin_xy_m().x()) / grid.resolution_m()));
    const int y1 = static_cast<int>(std::lround((r.y_max - grid.origin_xy_m().y()) / grid.resolution_m())) - 1;
    for (int row = 0; row < r.height; ++row)
      for (int col = 0; col < r.width; ++col) {
        const int ix = x0 + col, iy = y1 - row;
        std::uint8_t* px = &r.rgb[(static_cast<std::size_t>(row) * r.width + col) * 3];
        cv::Vec3b c{200, 200, 200};
        std::size_t bin = 4;
        if (grid.Observed(ix, iy)) {
          const double p = grid.Probability(ix, iy);
          for (std::size_t k = 0; k < 4; ++k)
            if (p >= bins[k].lo && p < bins[k].hi) {
              c = bins[k].rgb;
              bin = k;
            }
        }
        drawn[bin] = true;
        px[0] = c[0];
        px[1] = c[1];
        px[2] = c[2];
      }
    ax.Image(r);
    for (std::size_t k = 0; k < 4; ++k)
      if (drawn[k]) ax.LegendPatch(plot::Rgb(bins[k].rgb[0], bins[k].rgb[1], bins[k].rgb[2]), bins[k].label);
    if (drawn[4]) ax.LegendPatch(plot::Rgb(200, 200, 200), "not observed");
    DrawRover(ax, last.T_site_body, fov);
  }
  {
    plot::Axes& ax = map_panel("Obstacle map (map.pgm's occupied cells)");
    ax.Image(classes);
    AddHazardLegend(ax, grid);
    DrawRover(ax, last.T_site_body, fov);
  }
  return figure;
}

}  // namespace

io::SiteRaster CostmapRaster(const hazard::OccupancyGrid& grid) {
  io::SiteRaster raster;
  raster.values = cv::Mat(grid.height(), grid.width(), CV_8U);
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      raster.values.at<std::uint8_t>(grid.height() - 1 - iy, ix) =
          grid.Observed(ix, iy) ? static_cast<std::uint8_t>(std::lround(100 * grid.Probability(ix, iy))) : 255;
    }
  }
  raster.cell_size_m = grid.resolution_m();
  raster.min_x_m = grid.origin_xy_m().x();
  raster.max_y_m = grid.origin_xy_m().y() + grid.height() * grid.resolution_m();
  raster.nodata = 255;
  return raster;
}

CostmapExport ExportCostmap(store::Store& store, const CostmapExportOptions& options) {
  if (!(options.free_threshold > 0 && options.free_threshold < 1)) throw InputError("--free-threshold must be in (0, 1)");
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const store::RigRecord rig = store.ResolveRig(traverse, options.rig);
  const StoredHazardRun run = ListHazardRun(store, traverse, rig);
  const hazard::OccupancyGrid grid = LoadFinalGrid(store, traverse, rig);
  const store::SiteRecord site = store.GetSite(traverse.site_id);
  const fs::path dir = options.out_dir;
  EnsureDirectory(dir);
  CostmapExport out;
  out.width_cells = grid.width();
  out.height_cells = grid.height();
  const cv::Mat obstacle_map = grid.ObstacleMask();  // once, for the count and map.pgm
  out.obstacle_cells = cv::countNonZero(obstacle_map);

  // map_server pair: trinary image (0 occupied, 254 free, 205 unknown), negate 0, so that
  // p = (255 - v) / 255 is 1 occupied, 0.004 free and 0.196 unknown (free_thresh 0.196 excludes it).
  out.pgm_path = (dir / "map.pgm").string();
  if (!cv::imwrite(out.pgm_path, grid.ToMapServerImage(obstacle_map, options.free_threshold))) {
    throw InputError(out.pgm_path + ": cannot write");
  }
  out.yaml_path = (dir / "map.yaml").string();
  out.depth_source = run.depth_source;
  const std::string depths = DescribeDepthSource(run.depth_source);
  char yaml[2048];
  std::snprintf(yaml, sizeof yaml,
                "# rovernav export costmap: traverse '%s', rig '%s', %d frames\n"
                "# (Vision-based obstacle detection for planetary rovers, section 2.3)\n"
                "# depths: %s\n"
                "# frame: site ENU (x east, y north) of site '%s', origin lat %.9f lon %.9f height %.3f m (%s)\n"
                "image: map.pgm\nmode: trinary\nresolution: %.6f\norigin: [%.6f, %.6f, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
                traverse.name.c_str(), rig.rig.name.c_str(), static_cast<int>(run.frames.size()), depths.c_str(),
                site.name.c_str(),
                site.origin_lat_deg, site.origin_lon_deg, site.origin_height_m, site.body.c_str(), grid.resolution_m(),
                grid.origin_xy_m().x(), grid.origin_xy_m().y());
  WriteFileAtomic(out.yaml_path, yaml);

  out.geotiff_path = (dir / "costmap.tif").string();
  out.geotransform = io::WriteSiteRasterGeoTiff(out.geotiff_path, CostmapRaster(grid), SiteOf(site),
                                                SiteCrsWkt(site.body, site.origin_lat_deg, site.origin_lon_deg));

  // Figure 4 of the last frame.
  const store::HazardFrameRecord last = *store::FindHazardFrame(store, run.frames.back());
  const store::FrameRecord frame = store.GetFrame(run.frames.back());
  const cv::Mat left = io::ToGray8(io::DecodeImage(frame.left_image, "frame " + std::to_string(frame.id.value) + " left image").pixels);
  out.png_path = (dir / "figure4.png").string();
  Figure4(left, last, grid, rig).SavePng(out.png_path);
  return out;
}

ElevationExport ExportElevation(store::Store& store, const ElevationExportOptions& options) {
  CheckGeoTiffOutPath(options.out_path);
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  std::optional<store::RigId> rig;
  if (!options.rig.empty()) rig = store.ResolveRig(traverse, options.rig).id;
  std::vector<store::ElevationMapRecord> maps;
  for (const store::FrameInfo& info : store.ListFrames(traverse.id, rig)) {
    if (auto m = store::FindElevationMap(store, info.id)) maps.push_back(std::move(*m));
  }
  if (maps.empty()) {
    throw InputError(store.db().path() + ": traverse '" + traverse.name + "' has no elevation maps; run rovernav map first");
  }
  // Mosaic on the finest cell size over the union of the maps; each cell the point-count weighted
  // mean of the maps' mean heights at its centre.
  double cell = std::numeric_limits<double>::infinity(), min_x = cell, max_y = -cell, max_x = -cell, min_y = cell;
  for (const auto& m : maps) {
    cell = std::min(cell, m.cell_size_m);
    min_x = std::min(min_x, m.min_x_m);
    max_y = std::max(max_y, m.max_y_m);
    max_x = std::max(max_x, m.min_x_m + m.cols * m.cell_size_m);
    min_y = std::min(min_y, m.max_y_m - m.rows * m.cell_size_m);
  }
  const int cols = static_cast<int>(std::ceil((max_x - min_x) / cell - 1e-9));
  const int rows = static_cast<int>(std::ceil((max_y - min_y) / cell - 1e-9));
  if (static_cast<double>(rows) * cols > 4e8) throw InputError("export elevation: mosaic larger than 4e8 cells");
  cv::Mat sum(rows, cols, CV_64F, cv::Scalar(0)), weight(rows, cols, CV_64F, cv::Scalar(0));
  for (const auto& m : maps) {
    for (int r = 0; r < rows; ++r) {
      const double y = max_y - (r + 0.5) * cell;
      const int mr = static_cast<int>(std::floor((m.max_y_m - y) / m.cell_size_m));
      if (mr < 0 || mr >= m.rows) continue;
      for (int c = 0; c < cols; ++c) {
        const double x = min_x + (c + 0.5) * cell;
        const int mc = static_cast<int>(std::floor((x - m.min_x_m) / m.cell_size_m));
        if (mc < 0 || mc >= m.cols) continue;
        const std::size_t k = static_cast<std::size_t>(mr) * m.cols + mc;
        const float h = m.mean_height_m[k];
        const int n = m.point_count[k];
        if (!std::isfinite(h) || n <= 0) continue;
        sum.at<double>(r, c) += static_cast<double>(n) * h;
        weight.at<double>(r, c) += n;
      }
    }
  }
  const store::SiteRecord site = store.GetSite(traverse.site_id);
  constexpr double kNoData = -32768;
  io::SiteRaster raster;
  raster.values = cv::Mat(rows, cols, CV_32F);
  ElevationExport out;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double w = weight.at<double>(r, c);
      raster.values.at<float>(r, c) =
          w > 0 ? static_cast<float>(site.origin_height_m + sum.at<double>(r, c) / w) : static_cast<float>(kNoData);
      out.filled_cells += w > 0;
    }
  }
  raster.cell_size_m = cell;
  raster.min_x_m = min_x;
  raster.max_y_m = max_y;
  raster.nodata = kNoData;
  out.geotransform =
      io::WriteSiteRasterGeoTiff(options.out_path, raster, SiteOf(site),
                                 SiteCrsWkt(site.body, site.origin_lat_deg, site.origin_lon_deg));
  out.maps = static_cast<int>(maps.size());
  out.rows = rows;
  out.cols = cols;
  out.cell_size_m = cell;
  return out;
}

}  // namespace rovernav::pipeline
