#include "pipeline/localize_geo.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace rovernav::pipeline {

SiteFrame SiteFrameOf(const store::SiteRecord& site) {
  Ellipsoid ellipsoid{site.body, site.a_m, site.inv_f > 0 ? 1.0 / site.inv_f : 0.0};
  return SiteFrame(ellipsoid, {site.origin_lat_deg, site.origin_lon_deg, site.origin_height_m});
}

namespace {

GeoTransform GeoOf(const store::TileRecord& tile) {
  if (tile.geotransform.size() != 6) throw InputError("orbital tile " + tile.path + ": geotransform does not have 6 values");
  return GeoTransform::FromValues(tile.geotransform);
}

}  // namespace

GeoContext::GeoContext(const store::SiteRecord& site_record, const store::TileRecord& tile)
    : site(SiteFrameOf(site_record)), crs(tile.crs_wkt), geo_(GeoOf(tile)), width_(tile.width), height_(tile.height) {}

store::GeoPosition GeoContext::ToGeo(const Eigen::Vector3d& p_map) const {
  const Geodetic g = site.ToGeodetic(p_map);
  const Eigen::Vector2d en = crs.ProjectedFromGeodetic(g.lat_deg, g.lon_deg);
  return {g.lat_deg, g.lon_deg, g.height_m, en.x(), en.y()};
}

Eigen::Vector2d GeoContext::MapToPixel(const Eigen::Vector3d& p_map) const {
  const store::GeoPosition g = ToGeo(p_map);
  return geo_.PixelOfProjected(g.easting_m, g.northing_m);
}

Eigen::Vector4d GeoContext::TileBoundsMap() const {
  Eigen::Vector4d b(INFINITY, INFINITY, -INFINITY, -INFINITY);
  for (double col : {0.0, static_cast<double>(width_)}) {
    for (double row : {0.0, static_cast<double>(height_)}) {
      const Eigen::Vector2d corner = geo_.ProjectedOfCorner(col, row);
      const Geodetic g = crs.GeodeticFromProjected(corner.x(), corner.y());
      const Eigen::Vector3d p = site.FromGeodetic({g.lat_deg, g.lon_deg, site.origin().height_m});
      b[0] = std::min(b[0], p.x());
      b[1] = std::min(b[1], p.y());
      b[2] = std::max(b[2], p.x());
      b[3] = std::max(b[3], p.y());
    }
  }
  return b;
}

}  // namespace rovernav::pipeline
