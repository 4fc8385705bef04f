#include "io/raster.h"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "geometry/geo_transform.h"
#include "geometry/quiet_gdal.h"

namespace rovernav::io {
namespace {

struct DatasetCloser {
  void operator()(GDALDataset* dataset) const { GDALClose(dataset); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

// GDAL prints its errors on stderr ("ERROR 1: ..."); while one lives, they are only recorded, for
// the one line of the InputError that reports them.
// " (GDAL's last message)", or nothing when it left none.
std::string GdalReason() {
  const std::string reason = CPLGetLastErrorMsg();
  return reason.empty() ? "" : " (" + reason + ")";
}

DatasetPtr OpenDataset(const std::string& path) {
  // GDAL's own message for a missing file is that it cannot open it; say what is wrong. (GDAL's
  // virtual paths, /vsi..., are not on the file system.)
  std::error_code ec;
  if (path.rfind("/vsi", 0) != 0 && !std::filesystem::exists(path, ec))
    throw InputError(path + ": no such file");
  GDALAllRegister();
  const QuietGdal quiet;
  DatasetPtr dataset(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!dataset) {
    throw InputError(path + ": GDAL cannot open it as a raster" + GdalReason());
  }
  return dataset;
}

struct Bounds {
  double min_x, max_x, min_y, max_y;
};

Bounds FootprintOf(const RasterInfo& r) {
  Bounds bounds{INFINITY, -INFINITY, INFINITY, -INFINITY};
  const GeoTransform geo(r.geotransform);
  for (double col : {0.0, static_cast<double>(r.width)}) {
    for (double row : {0.0, static_cast<double>(r.height)}) {
      const Eigen::Vector2d corner = geo.ProjectedOfCorner(col, row);
      const double x = corner.x(), y = corner.y();
      bounds.min_x = std::min(bounds.min_x, x);
      bounds.max_x = std::max(bounds.max_x, x);
      bounds.min_y = std::min(bounds.min_y, y);
      bounds.max_y = std::max(bounds.max_y, y);
    }
  }
  return bounds;
}

}  // namespace

RasterInfo ReadRasterInfo(const std::string& path) {
  DatasetPtr dataset = OpenDataset(path);
  RasterInfo info;
  info.path = path;
  info.driver = dataset->GetDriver() ? dataset->GetDriver()->GetDescription() : "unknown";
  info.width = dataset->GetRasterXSize();
  info.height = dataset->GetRasterYSize();
  info.band_count = dataset->GetRasterCount();
  if (info.band_count < 1) throw InputError(path + ": raster has no bands");
  const OGRSpatialReference* srs = dataset->GetSpatialRef();
  if (srs == nullptr || srs->IsEmpty()) {
    throw InputError(path + ": raster has no georeferencing (no coordinate reference system)");
  }
  if (dataset->GetGeoTransform(info.geotransform.data()) != CE_None) {
    throw InputError(path + ": raster has no georeferencing (no geotransform)");
  }
  const std::array<double, 6> identity = {0, 1, 0, 0, 0, 1};
  if (info.geotransform == identity) throw InputError(path + ": raster has no georeferencing (identity geotransform)");
  char* wkt = nullptr;
  const char* options[] = {"FORMAT=WKT2_2018", nullptr};
  srs->exportToWkt(&wkt, options);
  info.crs_wkt = wkt ? wkt : "";
  CPLFree(wkt);
  const double step = std::hypot(info.geotransform[1], info.geotransform[4]);
  if (srs->IsGeographic()) {
    info.pixel_scale_m = step * M_PI / 180.0 * srs->GetSemiMajor();
  } else {
    info.pixel_scale_m = step * srs->GetLinearUnits();
  }
  const auto angle = [&](const char* key, double lo, double hi) -> std::optional<double> {
    const char* text = dataset->GetMetadataItem(key);
    if (text == nullptr) return std::nullopt;
    char* end = nullptr;
    const double value = std::strtod(text, &end);
    if (end == text || *end != '\0' || !(value >= lo && value <= hi))
      throw InputError(path + ": metadata item " + key + " '" + text + "' is not an angle in [" + std::to_string(lo) +
                       ", " + std::to_string(hi) + "] degrees");
    return value;
  };
  info.sun_azimuth_deg = angle("SUN_AZIMUTH", -360, 360);
  info.sun_elevation_deg = angle("SUN_ELEVATION", -90, 90);
  return info;
}

bool RastersOverlap(const RasterInfo& a, const RasterInfo& b) {
  OGRSpatialReference srs_a, srs_b;
  srs_a.importFromWkt(a.crs_wkt.c_str());
  srs_b.importFromWkt(b.crs_wkt.c_str());
  srs_a.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  srs_b.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  const Bounds bounds_a = FootprintOf(a);
  Bounds bounds_b = FootprintOf(b);
  if (!srs_a.IsSame(&srs_b)) {
    std::unique_ptr<OGRCoordinateTransformation> transform(OGRCreateCoordinateTransformation(&srs_b, &srs_a));
    if (!transform) throw InputError(b.path + ": cannot relate its CRS to the CRS of " + a.path);
    double xs[4] = {bounds_b.min_x, bounds_b.max_x, bounds_b.min_x, bounds_b.max_x};
    double ys[4] = {bounds_b.min_y, bounds_b.min_y, bounds_b.max_y, bounds_b.max_y};
    if (!transform->Transform(4, xs, ys)) throw InputError(b.path + ": footprint cannot be taken into the CRS of " + a.path);
    bounds_b = {*std::min_element(xs, xs + 4), *std::max_element(xs, xs + 4), *std::min_element(ys, ys + 4),
                *std::max_element(ys, ys + 4)};
  }
  return bounds_a.min_x < bounds_b.max_x && bounds_b.min_x < bounds_a.max_x && bounds_a.min_y < bounds_b.max_y &&
         bounds_b.min_y < bounds_a.max_y;
}

cv::Mat ReadRasterPixels(const std::string& path, bool colour) {
  DatasetPtr dataset = OpenDataset(path);
  const int width = dataset->GetRasterXSize();
  const int height = dataset->GetRasterYSize();
  const int bands = colour ? std::min(3, dataset->GetRasterCount()) : 1;
  const GDALDataType type = dataset->GetRasterBand(1)->GetRasterDataType();
  int depth = CV_32F;
  GDALDataType read_type = GDT_Float32;
  if (type == GDT_Byte) {
    depth = CV_8U;
    read_type = GDT_Byte;
  } else if (type == GDT_UInt16) {
    depth = CV_16U;
    read_type = GDT_UInt16;
  }
  std::vector<cv::Mat> planes;
  const QuietGdal quiet;
  for (int band = 1; band <= bands; ++band) {
    cv::Mat plane(height, width, depth);
    if (dataset->GetRasterBand(band)->RasterIO(GF_Read, 0, 0, width, height, plane.data, width, height, read_type, 0,
                                               0) != CE_None) {
      throw InputError(path + ": cannot read band " + std::to_string(band) + GdalReason());
    }
    planes.push_back(plane);
  }
  if (bands == 1) return planes.front();
  if (bands == 3) std::swap(planes[0], planes[2]);  // RGB -> BGR
  cv::Mat merged;
  cv::merge(planes, merged);
  return merged;
}

void CheckRasterPixels(const std::string& path) {
  DatasetPtr dataset = OpenDataset(path);
  const int width = dataset->GetRasterXSize(), height = dataset->GetRasterYSize();
  const QuietGdal quiet;
  for (int band = 1; band <= dataset->GetRasterCount(); ++band) {
    GDALRasterBand* raster_band = dataset->GetRasterBand(band);
    // Strips of whole blocks, about 16 MB each as float64, so that a large tile is read in a
    // bounded buffer.
    int block_cols = 0, block_rows = 0;
    raster_band->GetBlockSize(&block_cols, &block_rows);
    block_rows = std::max(1, block_rows);
    const std::int64_t block_bytes = static_cast<std::int64_t>(width) * block_rows * 8;
    const std::int64_t strip_blocks = std::max<std::int64_t>(1, (std::int64_t{16} << 20) / block_bytes);
    const int strip_rows = static_cast<int>(std::min<std::int64_t>(height, block_rows * strip_blocks));
    std::vector<double> buffer(static_cast<std::size_t>(width) * static_cast<std::size_t>(strip_rows));
    for (int row = 0; row < height; row += strip_rows) {
      const int rows = std::min(strip_rows, height - row);
      if (raster_band->RasterIO(GF_Read, 0, row, width, rows, buffer.data(), width, rows, GDT_Float64, 0,
                                0) != CE_None) {
        throw InputError(path + ": cannot read the pixels of band " + std::to_string(band) + " from row " +
                         std::to_string(row) + GdalReason() + "; is the file truncated?");
      }
    }
  }
}

}  // namespace rovernav::io
