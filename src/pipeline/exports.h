#pragma once
// `rovernav export costmap` (the final hazard occupancy grid as a ROS/Nav2 map_server pair, a
// GeoTIFF in the site's CRS and a PNG in the style of 001's Figure 4) and `rovernav export
// elevation` (the mosaic of the stored elevation maps as a GeoTIFF DEM in the site's CRS).
#include <array>
#include <string>

#include "hazard/occupancy_grid.h"
#include "io/geotiff.h"
#include "store/store.h"

namespace rovernav::pipeline {

struct CostmapExportOptions {
  std::string traverse;        // empty: the store's only traverse
  std::string rig;  // empty: the traverse's primary rig
  std::string out_dir;         // created when missing
  double free_threshold = 0.25;  // map.pgm: observed cells with p below this are free
};

struct CostmapExport {
  std::string yaml_path, pgm_path, geotiff_path, png_path;
  int width_cells = 0, height_cells = 0;
  int obstacle_cells = 0;
  std::array<double, 6> geotransform{};  // of the GeoTIFF, in the site's CRS
  std::string depth_source;  // of the run: 'stereo', or 'truth' (hazard --truth-depth, a diagnostic)
};

CostmapExport ExportCostmap(store::Store& store, const CostmapExportOptions& options);

// The costmap GeoTIFF's raster (also `export gpkg`'s FILE_costmap.tif): occupancy in percent
// (0..100), 255 for never-observed cells, row 0 north.
io::SiteRaster CostmapRaster(const hazard::OccupancyGrid& grid);

struct ElevationExportOptions {
  std::string traverse;
  std::string rig;             // empty: elevation maps of every rig
  std::string out_path;        // FILE.tif or FILE.tiff in an existing folder (else InputError)
};

struct ElevationExport {
  int maps = 0;                // elevation maps mosaicked
  int rows = 0, cols = 0, filled_cells = 0;
  double cell_size_m = 0;
  std::array<double, 6> geotransform{};
};

// Nodata -32768; heights above the body's sphere/ellipsoid = site origin height + site z
// (curvature neglected, as the simulator's DEM).
ElevationExport ExportElevation(store::Store& store, const ElevationExportOptions& options);

}  // namespace rovernav::pipeline
