#pragma once
// Between localization's map frame (the site's ENU frame) and the planet: geodetic coordinates
// through GeographicLib (SiteFrame), the tile's CRS and pixels through GDAL/PROJ (CrsConverter).
// Latitude/longitude are taken to be on the same body figure in both (true for the Mars sphere
// CRSs; a site on the IAU 2000 ellipsoid against a sphere CRS differs by the datum shift).
#include <Eigen/Core>

#include "geometry/crs.h"
#include "geometry/geodesy.h"
#include "geometry/geo_transform.h"
#include "store/localize_table.h"
#include "store/records.h"

namespace rovernav::pipeline {

class GeoContext {
 public:
  GeoContext(const store::SiteRecord& site, const store::TileRecord& tile);
  store::GeoPosition ToGeo(const Eigen::Vector3d& p_map) const;
  // (col, row) of the tile's pixel grid: pixel centres at integers (geometry/geo_transform.h).
  Eigen::Vector2d MapToPixel(const Eigen::Vector3d& p_map) const;
  // min east, min north, max east, max north of the tile's corners in the map frame.
  Eigen::Vector4d TileBoundsMap() const;

  SiteFrame site;
  CrsConverter crs;

 private:
  GeoTransform geo_;
  int width_ = 0, height_ = 0;
};

SiteFrame SiteFrameOf(const store::SiteRecord& site);

}  // namespace rovernav::pipeline
