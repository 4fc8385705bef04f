#pragma once
// The one GeoTIFF writer (GDAL): rasters in a projected CRS, written whole or a block of rows at a
// time, and site-frame rasters (x east, y north, metres) resampled into the site's map CRS. Used
// by `rovernav export costmap`, `rovernav export elevation` and the simulator's orbital products.
#include <array>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "geometry/geodesy.h"

namespace rovernav::io {

// pixels: CV_8UC1, CV_8UC3 (BGR, written as RGB bands), CV_16UC1 or CV_32FC1; row 0 is the
// raster's first line (geotransform order). DEFLATE-compressed. InputError naming the path when
// GDAL cannot create or write it, or the type is not one of these.
void WriteGeoTiff(const std::string& path, const cv::Mat& pixels, const std::array<double, 6>& geotransform,
                  const std::string& crs_wkt, std::optional<double> nodata = std::nullopt);

// A GeoTIFF of width x height pixels of `type` (as WriteGeoTiff takes), created with WriteGeoTiff's
// options and georeferencing and written a block of rows at a time (rasters too large to hold
// whole). InputError naming the path as WriteGeoTiff's. The file is complete once Close() (or the
// destructor) has run.
class GeoTiffWriter {
 public:
  GeoTiffWriter(const std::string& path, int width, int height, int type, const std::array<double, 6>& geotransform,
                const std::string& crs_wkt, std::optional<double> nodata = std::nullopt);
  ~GeoTiffWriter();
  GeoTiffWriter(const GeoTiffWriter&) = delete;
  GeoTiffWriter& operator=(const GeoTiffWriter&) = delete;

  // rows: `type`, width columns, written from raster row row0 (BGR as RGB bands).
  void WriteRows(int row0, const cv::Mat& rows);
  // A dataset metadata item (TIFF GDAL_METADATA tag), e.g. the illumination of an orthoimage.
  void SetMetadataItem(const std::string& key, const std::string& value);
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A single-band raster on the site frame's axes: cell (row, col) covers
// x in [min_x_m + col*c, min_x_m + (col+1)*c), y in [max_y_m - (row+1)*c, max_y_m - row*c).
struct SiteRaster {
  cv::Mat values;          // CV_8UC1 or CV_32FC1, row 0 north
  double cell_size_m = 0;
  double min_x_m = 0, max_y_m = 0;
  double nodata = 0;       // value of empty cells (NaN allowed for CV_32F)
};

// Resamples `raster` (nearest cell) onto a north-up grid of the same cell size in crs_wkt, covering
// the raster's footprint, and writes it. Pixels outside the raster get `nodata`. Returns the
// geotransform written.
std::array<double, 6> WriteSiteRasterGeoTiff(const std::string& path, const SiteRaster& raster, const SiteFrame& site,
                                             const std::string& crs_wkt);

}  // namespace rovernav::io
