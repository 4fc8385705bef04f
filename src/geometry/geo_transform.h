#pragma once
// One raster geometry for every georeferenced raster (orbital tiles, DEMs, exports, the
// simulator's GeoTIFFs). GDAL's geotransform maps a raster's continuous pixel-corner coordinates
// (P, L) to projected coordinates (x, y), as GDALApplyGeoTransform does:
//   x = t0 + P t1 + L t2,   y = t3 + P t4 + L t5.
// rovernav indexes pixels by their centres: pixel (col, row) is the square around (col, row), so
// index coordinates are P - 0.5 and L - 0.5. At 0.25 m/px the half pixel is 12.5 cm.
#include <array>
#include <span>

#include <Eigen/Core>

namespace rovernav {

class GeoTransform {
 public:
  // t in GDAL order: x0, dx/dcol, dx/drow, y0, dy/dcol, dy/drow. InputError when it is singular.
  explicit GeoTransform(const std::array<double, 6>& t);
  // InputError when t has not 6 values or is singular.
  static GeoTransform FromValues(std::span<const double> t);

  // Projected coordinates of the centre convention's (col, row): the pixel centre at integers.
  Eigen::Vector2d ProjectedOfPixel(double col, double row) const { return ProjectedOfCorner(col + 0.5, row + 0.5); }
  // The pixel index coordinates (col, row) of a projected point (the inverse of ProjectedOfPixel).
  Eigen::Vector2d PixelOfProjected(double x, double y) const;
  // GDAL's convention: (P, L) = (0, 0) is the raster's outer corner.
  Eigen::Vector2d ProjectedOfCorner(double P, double L) const {
    return {t_[0] + P * t_[1] + L * t_[2], t_[3] + P * t_[4] + L * t_[5]};
  }

  const std::array<double, 6>& values() const { return t_; }
  bool north_up() const { return t_[2] == 0 && t_[4] == 0; }

 private:
  std::array<double, 6> t_;
  double det_ = 1;
};

}  // namespace rovernav
