#pragma once
// Orbital tiles as the algorithms take them: the image as 8 bits, and the DEM sampled at a
// projected point (the tile's ROIs' elevations).
#include <optional>

#include <opencv2/core.hpp>

#include "geometry/geo_transform.h"

namespace rovernav::io {

// An orbital image as 8 bits: 8-bit bands as they are, deeper ones (HiRISE ISIS3 cubes are
// 16-bit or float) as grey stretched from the 1st to the 99th percentile (floor rank) of their
// valid pixels; ISIS special pixels (huge negatives) and NaN become 0.
cv::Mat OrbitalImage8(const cv::Mat& pixels);

// The DEM (CV_32F posts on dem_geo's grid) bilinearly at projected (x, y); nullopt outside its
// footprint (half a post beyond the outer post centres is still inside) or next to a no-data post
// (NaN or below -1e4 m).
std::optional<double> SampleDem(const cv::Mat& dem32, const GeoTransform& dem_geo, double x, double y);

}  // namespace rovernav::io
