#include "geometry/crs.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/error.h"

namespace rovernav {
namespace {

// GDAL prints its own error messages; we report them through InputError instead.
class QuietGdalErrors {
 public:
  QuietGdalErrors() { CPLPushErrorHandler(CPLQuietErrorHandler); }
  ~QuietGdalErrors() { CPLPopErrorHandler(); }
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;
};

std::string LastGdalError() {
  const char* message = CPLGetLastErrorMsg();
  return (message && *message) ? std::string(": ") + message : std::string();
}

std::string ExportWkt(const OGRSpatialReference& srs) {
  char* wkt = nullptr;
  if (srs.exportToWkt(&wkt) != OGRERR_NONE || wkt == nullptr) {
    CPLFree(wkt);
    throw InputError("cannot export CRS to WKT" + LastGdalError());
  }
  std::string result(wkt);
  CPLFree(wkt);
  return result;
}

struct TransformDeleter {
  void operator()(OGRCoordinateTransformation* transform) const {
    OGRCoordinateTransformation::DestroyCT(transform);
  }
};
using TransformPtr = std::unique_ptr<OGRCoordinateTransformation, TransformDeleter>;

}  // namespace

struct CrsConverter::Impl {
  OGRSpatialReference projected;
  OGRSpatialReference geographic;
  TransformPtr to_projected;
  TransformPtr to_geographic;
  std::mutex mutex;  // PROJ transformation objects must not be used by two threads at once
};

CrsConverter::CrsConverter(const std::string& wkt) : impl_(std::make_unique<Impl>()) {
  const QuietGdalErrors quiet;
  CPLErrorReset();
  if (wkt.empty() || impl_->projected.importFromWkt(wkt.c_str()) != OGRERR_NONE) {
    throw InputError("CRS WKT does not parse" + LastGdalError());
  }
  if (!impl_->projected.IsProjected()) throw InputError("CRS WKT is not a projected CRS");
  // Explicit axis order: geographic (lon, lat) and projected (easting, northing).
  impl_->projected.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRSpatialReference> geographic(impl_->projected.CloneGeogCS());
  if (!geographic) throw InputError("CRS WKT has no geographic datum" + LastGdalError());
  impl_->geographic = *geographic;
  impl_->geographic.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  impl_->to_projected.reset(OGRCreateCoordinateTransformation(&impl_->geographic, &impl_->projected));
  impl_->to_geographic.reset(OGRCreateCoordinateTransformation(&impl_->projected, &impl_->geographic));
  if (!impl_->to_projected || !impl_->to_geographic) {
    throw InputError("PROJ cannot build a transformation for this CRS" + LastGdalError());
  }
}

CrsConverter::~CrsConverter() = default;
CrsConverter::CrsConverter(CrsConverter&&) noexcept = default;
CrsConverter& CrsConverter::operator=(CrsConverter&&) noexcept = default;

Eigen::Vector2d CrsConverter::ProjectedFromGeodetic(double lat_deg, double lon_deg) const {
  double x = lon_deg, y = lat_deg;
  const std::lock_guard lock(impl_->mutex);
  const QuietGdalErrors quiet;
  if (!std::isfinite(x) || !std::isfinite(y) || !impl_->to_projected->Transform(1, &x, &y)) {
    throw InputError("cannot project lat " + std::to_string(lat_deg) + ", lon " + std::to_string(lon_deg) +
                     " into " + std::string(impl_->projected.GetName() ? impl_->projected.GetName() : "CRS"));
  }
  return {x, y};
}

Geodetic CrsConverter::GeodeticFromProjected(double easting_m, double northing_m) const {
  double x = easting_m, y = northing_m;
  const std::lock_guard lock(impl_->mutex);
  const QuietGdalErrors quiet;
  if (!std::isfinite(x) || !std::isfinite(y) || !impl_->to_geographic->Transform(1, &x, &y)) {
    throw InputError("cannot convert easting " + std::to_string(easting_m) + ", northing " +
                     std::to_string(northing_m) + " to latitude/longitude");
  }
  Geodetic geodetic;
  geodetic.lon_deg = x;
  geodetic.lat_deg = y;
  return geodetic;
}

std::string CrsConverter::Name() const {
  const char* name = impl_->projected.GetName();
  return name ? name : "";
}

std::string CrsConverter::Wkt() const { return ExportWkt(impl_->projected); }

std::string CrsConverter::Proj4() const {
  const QuietGdalErrors quiet;
  char* proj4 = nullptr;
  if (impl_->projected.exportToProj4(&proj4) != OGRERR_NONE || proj4 == nullptr) {
    CPLFree(proj4);
    throw InputError("cannot export CRS to a PROJ string" + LastGdalError());
  }
  std::string result(proj4);
  CPLFree(proj4);
  while (!result.empty() && result.back() == ' ') result.pop_back();
  return result;
}

Ellipsoid CrsConverter::GeographicEllipsoid() const {
  Ellipsoid ellipsoid;
  ellipsoid.a_m = impl_->projected.GetSemiMajor();
  const double inverse_flattening = impl_->projected.GetInvFlattening();
  ellipsoid.flattening = inverse_flattening > 0 ? 1.0 / inverse_flattening : 0.0;  // 0 means a sphere
  ellipsoid.body = std::abs(ellipsoid.a_m - 3396190.0) < 10000 ? "Mars" : "Earth";
  return ellipsoid;
}

std::string MarsEquirectangularWkt(double center_lon_deg, double standard_parallel_deg, double radius_m) {
  if (!std::isfinite(center_lon_deg) || !std::isfinite(standard_parallel_deg) || !(radius_m > 0) ||
      !std::isfinite(radius_m) || std::abs(standard_parallel_deg) >= 90) {
    throw InputError("Mars equirectangular CRS needs finite parameters, radius > 0, |parallel| < 90");
  }
  const QuietGdalErrors quiet;
  OGRSpatialReference srs;
  // The IAU Mars 2000 sphere (inverse flattening 0 = sphere in GDAL).
  srs.SetProjCS("Mars2000_Equirectangular");
  srs.SetGeogCS("GCS_Mars_2000_Sphere", "D_Mars_2000_Sphere", "Mars_2000_Sphere_IAU_IAG", radius_m, 0.0,
                "Reference_Meridian", 0.0);
  srs.SetEquirectangular2(0.0, center_lon_deg, standard_parallel_deg, 0.0, 0.0);
  srs.SetLinearUnits(SRS_UL_METER, 1.0);
  return ExportWkt(srs);
}

std::string UtmWgs84Wkt(int zone, bool north) {
  if (zone < 1 || zone > 60) throw InputError("UTM zone must be 1..60, got " + std::to_string(zone));
  const QuietGdalErrors quiet;
  OGRSpatialReference srs;
  if (srs.importFromEPSG((north ? 32600 : 32700) + zone) != OGRERR_NONE) {
    throw InputError("PROJ database has no UTM zone " + std::to_string(zone) + LastGdalError());
  }
  return ExportWkt(srs);
}

}  // namespace rovernav

namespace rovernav {

std::string SiteCrsWkt(const std::string& body, double lat_deg, double lon_deg) {
  if (!std::isfinite(lat_deg) || !std::isfinite(lon_deg)) throw InputError("site CRS: non-finite origin");
  if (body == "Earth") {
    const int zone = std::clamp(static_cast<int>(std::floor((lon_deg + 180.0) / 6.0)) + 1, 1, 60);
    return UtmWgs84Wkt(zone, lat_deg >= 0);
  }
  if (body == "Mars") return MarsEquirectangularWkt(lon_deg, std::round(lat_deg));
  throw InputError("site CRS: unknown body '" + body + "' (Mars or Earth)");
}

}  // namespace rovernav
