#include "geometry/geo_transform.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace rovernav {

GeoTransform::GeoTransform(const std::array<double, 6>& t) : t_(t), det_(t[1] * t[5] - t[2] * t[4]) {
  if (!(std::isfinite(det_) && det_ != 0)) throw InputError("a geotransform must be invertible (pixel size not 0)");
}

GeoTransform GeoTransform::FromValues(std::span<const double> t) {
  if (t.size() != 6) throw InputError("a geotransform has 6 values, not " + std::to_string(t.size()));
  return GeoTransform({t[0], t[1], t[2], t[3], t[4], t[5]});
}

Eigen::Vector2d GeoTransform::PixelOfProjected(double x, double y) const {
  const double dx = x - t_[0], dy = y - t_[3];
  // A north-up raster divides by the pixel size (exactly as the readers did before the general
  // inverse was written); a rotated one solves the 2 x 2 system.
  if (north_up()) return {dx / t_[1] - 0.5, dy / t_[5] - 0.5};
  return {(t_[5] * dx - t_[2] * dy) / det_ - 0.5, (-t_[4] * dx + t_[1] * dy) / det_ - 0.5};
}

}  // namespace rovernav
