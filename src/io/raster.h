#pragma once
// Orbital rasters through GDAL (GeoTIFF, ISIS3, PDS3, JP2): georeferencing and pixels.
#include <array>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace rovernav::io {

struct RasterInfo {
  std::string path;
  std::string driver;       // GDAL short name, e.g. GTiff, ISIS3
  std::string crs_wkt;      // WKT2 of the raster's CRS
  std::array<double, 6> geotransform{};  // GDAL order: x0, dx/dcol, dx/drow, y0, dy/dcol, dy/drow
  int width = 0, height = 0, band_count = 0;
  double pixel_scale_m = 0;  // ground size of one column step, metres
  // The sun at the image's acquisition, from its metadata items SUN_AZIMUTH (degrees clockwise
  // from north) and SUN_ELEVATION (degrees), as Landsat products and the simulator write them.
  std::optional<double> sun_azimuth_deg, sun_elevation_deg;
};

// InputError naming the file when GDAL cannot open it or it has no CRS or no geotransform.
RasterInfo ReadRasterInfo(const std::string& path);

// True when the footprints of the two rasters intersect (b's corners taken into a's CRS).
bool RastersOverlap(const RasterInfo& a, const RasterInfo& b);

// Reads every pixel of every band, a strip at a time: InputError naming the file when GDAL cannot
// (a truncated or corrupt file whose header reads fine). Ingest checks a raster with it.
void CheckRasterPixels(const std::string& path);

// Band 1 (or bands 1-3 as BGR) as a cv::Mat of the raster's type (8/16-bit or float).
cv::Mat ReadRasterPixels(const std::string& path, bool colour = false);

}  // namespace rovernav::io
