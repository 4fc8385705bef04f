#include "io/geotiff.h"

#include <cpl_string.h>
#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/error.h"
#include "geometry/crs.h"
#include "geometry/geo_transform.h"

namespace rovernav::io {
namespace {

struct GdalCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};

}  // namespace

struct GeoTiffWriter::Impl {
  std::string path;
  int width = 0, height = 0, type = 0;
  GDALDataType gdal_type = GDT_Byte;
  std::unique_ptr<GDALDataset, GdalCloser> ds;
};

GeoTiffWriter::GeoTiffWriter(const std::string& path, int width, int height, int type,
                             const std::array<double, 6>& geotransform, const std::string& crs_wkt,
                             std::optional<double> nodata)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->width = width;
  impl_->height = height;
  impl_->type = type;
  switch (CV_MAT_DEPTH(type)) {
    case CV_8U: impl_->gdal_type = GDT_Byte; break;
    case CV_16U: impl_->gdal_type = GDT_UInt16; break;
    case CV_32F: impl_->gdal_type = GDT_Float32; break;
    default: throw InputError(path + ": GeoTIFF writer takes 8/16-bit or float32 pixels");
  }
  const int bands = CV_MAT_CN(type);
  if (width < 1 || height < 1 || !(bands == 1 || (bands == 3 && impl_->gdal_type == GDT_Byte))) {
    throw InputError(path + ": GeoTIFF writer takes a non-empty 1-band or 8-bit 3-band image");
  }
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) throw Error("GDAL has no GTiff driver");
  char** options = nullptr;
  options = CSLSetNameValue(options, "COMPRESS", "DEFLATE");
  options = CSLSetNameValue(options, "PREDICTOR", impl_->gdal_type == GDT_Float32 ? "3" : "2");
  if (bands == 3) options = CSLSetNameValue(options, "PHOTOMETRIC", "RGB");
  impl_->ds.reset(driver->Create(path.c_str(), width, height, bands, impl_->gdal_type, options));
  CSLDestroy(options);
  if (!impl_->ds) throw InputError(path + ": GDAL cannot create the GeoTIFF");
  std::array<double, 6> gt = geotransform;
  if (impl_->ds->SetGeoTransform(gt.data()) != CE_None || impl_->ds->SetProjection(crs_wkt.c_str()) != CE_None) {
    throw InputError(path + ": GDAL cannot set the georeferencing");
  }
  if (nodata) {
    for (int b = 0; b < bands; ++b) impl_->ds->GetRasterBand(b + 1)->SetNoDataValue(*nodata);
  }
}

GeoTiffWriter::~GeoTiffWriter() = default;

void GeoTiffWriter::WriteRows(int row0, const cv::Mat& rows) {
  if (!impl_->ds) throw Error(impl_->path + ": GeoTIFF already closed");
  if (rows.type() != impl_->type || rows.cols != impl_->width || row0 < 0 || row0 + rows.rows > impl_->height) {
    throw InputError(impl_->path + ": rows of another type or size than the GeoTIFF's");
  }
  const int bands = rows.channels();
  std::vector<cv::Mat> planes;
  cv::split(rows.isContinuous() ? rows : rows.clone(), planes);
  for (int b = 0; b < bands; ++b) {
    // OpenCV colour is BGR: band 1 is red.
    cv::Mat plane = planes[static_cast<std::size_t>(bands == 3 ? 2 - b : b)];
    if (!plane.isContinuous()) plane = plane.clone();
    GDALRasterBand* band = impl_->ds->GetRasterBand(b + 1);
    if (band->RasterIO(GF_Write, 0, row0, rows.cols, rows.rows, plane.data, rows.cols, rows.rows, impl_->gdal_type, 0,
                       0) != CE_None) {
      throw InputError(impl_->path + ": GDAL failed writing band " + std::to_string(b + 1));
    }
  }
}

void GeoTiffWriter::SetMetadataItem(const std::string& key, const std::string& value) {
  if (impl_->ds->SetMetadataItem(key.c_str(), value.c_str()) != CE_None)
    throw InputError(impl_->path + ": GDAL cannot set the metadata item " + key);
}

void GeoTiffWriter::Close() { impl_->ds.reset(); }  // flush and close

void WriteGeoTiff(const std::string& path, const cv::Mat& pixels, const std::array<double, 6>& geotransform,
                  const std::string& crs_wkt, std::optional<double> nodata) {
  if (pixels.empty()) throw InputError(path + ": GeoTIFF writer takes a non-empty 1-band or 8-bit 3-band image");
  GeoTiffWriter writer(path, pixels.cols, pixels.rows, pixels.type(), geotransform, crs_wkt, nodata);
  writer.WriteRows(0, pixels);
  writer.Close();
}

std::array<double, 6> WriteSiteRasterGeoTiff(const std::string& path, const SiteRaster& raster, const SiteFrame& site,
                                             const std::string& crs_wkt) {
  if (raster.values.empty() || !(raster.values.type() == CV_8UC1 || raster.values.type() == CV_32FC1) ||
      !(raster.cell_size_m > 0)) {
    throw InputError(path + ": site raster must be a non-empty 8-bit or float32 grid with cell size > 0");
  }
  const CrsConverter crs(crs_wkt);
  const double c = raster.cell_size_m;
  const double max_x = raster.min_x_m + raster.values.cols * c, min_y = raster.max_y_m - raster.values.rows * c;
  double min_e = 1e300, max_e = -1e300, min_n = 1e300, max_n = -1e300;
  for (int k = 0; k < 4; ++k) {
    Geodetic g = site.ToGeodetic(Eigen::Vector3d((k & 1) ? max_x : raster.min_x_m, (k & 2) ? raster.max_y_m : min_y, 0));
    const Eigen::Vector2d en = crs.ProjectedFromGeodetic(g.lat_deg, g.lon_deg);
    min_e = std::min(min_e, en.x());
    max_e = std::max(max_e, en.x());
    min_n = std::min(min_n, en.y());
    max_n = std::max(max_n, en.y());
  }
  const int width = std::max(1, static_cast<int>(std::ceil((max_e - min_e) / c)));
  const int height = std::max(1, static_cast<int>(std::ceil((max_n - min_n) / c)));
  const std::array<double, 6> gt{min_e, c, 0, max_n, 0, -c};
  const GeoTransform geo(gt);
  cv::Mat out(height, width, raster.values.type());
  for (int r = 0; r < height; ++r) {
    for (int col = 0; col < width; ++col) {
      const Eigen::Vector2d centre = geo.ProjectedOfPixel(col, r);
      Geodetic g = crs.GeodeticFromProjected(centre.x(), centre.y());
      g.height_m = site.origin().height_m;
      const Eigen::Vector3d p = site.FromGeodetic(g);
      const int sc = static_cast<int>(std::floor((p.x() - raster.min_x_m) / c));
      const int sr = static_cast<int>(std::floor((raster.max_y_m - p.y()) / c));
      const bool inside = sc >= 0 && sr >= 0 && sc < raster.values.cols && sr < raster.values.rows;
      if (raster.values.type() == CV_8UC1) {
        out.at<std::uint8_t>(r, col) =
            inside ? raster.values.at<std::uint8_t>(sr, sc) : static_cast<std::uint8_t>(raster.nodata);
      } else {
        out.at<float>(r, col) = inside ? raster.values.at<float>(sr, sc) : static_cast<float>(raster.nodata);
      }
    }
  }
  WriteGeoTiff(path, out, gt, crs_wkt, raster.nodata);
  return gt;
}

}  // namespace rovernav::io
