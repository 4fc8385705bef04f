#pragma once
// Projected map coordinate reference systems through GDAL/PROJ: orbital DEMs and orthoimages come
// in a projected CRS (Mars equirectangular, UTM on Earth analog sites); this converts between a
// CRS's (easting, northing) and latitude/longitude. The latitude/longitude here are on the CRS's
// own geographic datum: the 3396190 m Mars sphere for the IAU Mars 2000 sphere CRSs, WGS84 for
// UTM/WGS84. They are not on SiteFrame's ellipsoid unless the two agree (see ellipsoid()).
#include <Eigen/Core>
#include <memory>
#include <string>

#include "geometry/geodesy.h"

namespace rovernav {

class CrsConverter {
 public:
  // Throws InputError when the WKT does not parse or is not a projected CRS.
  explicit CrsConverter(const std::string& wkt);
  ~CrsConverter();
  CrsConverter(CrsConverter&&) noexcept;
  CrsConverter& operator=(CrsConverter&&) noexcept;

  // (easting_m, northing_m) of a point on the CRS's geographic datum. Throws InputError when PROJ
  // cannot transform it.
  Eigen::Vector2d ProjectedFromGeodetic(double lat_deg, double lon_deg) const;
  // Latitude/longitude on the CRS's geographic datum (height_m is 0); lon_deg in [-180, 180]
  // (longitudes given as 0..360 east, e.g. a Mars 350 E center, come back as -10).
  Geodetic GeodeticFromProjected(double easting_m, double northing_m) const;

  std::string Name() const;               // the CRS's name from the WKT
  std::string Wkt() const;                // WKT1 as GDAL exports it
  std::string Proj4() const;              // the PROJ string (PostGIS's spatial_ref_sys.proj4text)
  Ellipsoid GeographicEllipsoid() const;  // the CRS's datum as an Ellipsoid (body "Mars" for a ~3396 km one)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// WKT of an equirectangular (equidistant cylindrical) CRS on a Mars sphere of radius_m:
// easting = R * cos(standard_parallel) * (lon - center_lon), northing = R * lat (both in radians).
std::string MarsEquirectangularWkt(double center_lon_deg, double standard_parallel_deg,
                                   double radius_m = 3396190);

// WKT of UTM zone 1..60 on WGS84 (EPSG 326xx north, 327xx south). Throws InputError for a bad zone.
std::string UtmWgs84Wkt(int zone, bool north);

}  // namespace rovernav

namespace rovernav {

// The site's map CRS as `rovernav simulate` writes its orbital products (docs/simulator.md):
// Mars: equirectangular on the 3396190 m sphere, centred on the site's longitude, standard parallel
// = the site latitude rounded to a whole degree; Earth: UTM on WGS84, the zone of the longitude.
std::string SiteCrsWkt(const std::string& body, double lat_deg, double lon_deg);

}  // namespace rovernav
