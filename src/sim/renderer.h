#pragma once
// Rover camera images by rasterising the terrain tiles as a triangle mesh into a z-buffer
// (level of detail chosen per tile so that a cell covers about a pixel), followed by a deferred
// pass that shades every pixel from the tile's precomputed Lambert radiance (cast shadows
// included) and a fine sand/gravel texture below the heightfield's post spacing.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <unordered_map>
#include <vector>

#include "geometry/camera.h"
#include "geometry/transform.h"
#include "sim/terrain.h"

namespace rovernav::sim {

struct CameraView {
  PinholeIntrinsics intrinsics;  // distortion must be zero (the simulator renders ideal pinholes)
  Rigid3d T_site_camera = Rigid3d::Identity();
};

struct RenderedView {
  cv::Mat radiance;  // CV_32F, Lambert radiance (sun irradiance 1)
  cv::Mat depth_m;   // CV_32F, z along the optical axis; 0 where no terrain (sky)
  cv::Mat label;     // CV_8U, Label values
  std::unordered_map<std::int64_t, int> rock_pixels;  // rock id -> pixels showing it
  std::vector<std::int64_t> rock_id;  // per pixel, row-major, -1 none; only with keep_rock_ids
};

// Periodic fine-texture tiles (sand grains, millimetre pebbles) pre-shaded under the scene's sun;
// two copies at incommensurate scales and orientations multiply, so no repetition is visible.
class FineTexture {
 public:
  FineTexture(const SimOptions& options, const std::array<double, 3>& sun_direction);
  // Multiplicative radiance factor (mean ~1) at a site position seen with footprint_m per pixel.
  float Factor(double x_m, double y_m, double z_m, double footprint_m, std::uint8_t label) const;

 private:
  float Lookup(double u, double v, double footprint_texels) const;
  std::vector<cv::Mat> levels_;  // mip pyramid of the tile, CV_32F, mean 1
  double texel_m_;
  double contrast_ground_, contrast_rock_;
};

struct RenderSettings {
  double max_range_m = 45;          // terrain beyond is not drawn
  double lod_pixels_per_cell = 1.0; // coarsen tiles until a cell spans at least this many pixels
  double sky_radiance = 0.06;       // at the horizon
  std::array<double, 3> sun_direction{0, 0, 1};
  // A CAHV eye renders its faces finer than its own pixels and resamples them: its texture is
  // filtered over footprint_scale face pixels, its own pixel, as a pinhole view's over one.
  double footprint_scale = 1.0;
  bool keep_rock_ids = false;       // fill RenderedView::rock_id (a CAHV eye resamples it)
};

// Tiles a view can see (within range and the horizontal field of view, conservative).
std::vector<std::array<std::int64_t, 2>> TilesForView(const Terrain& terrain, const CameraView& view,
                                                      double max_range_m);

// Renders one view. The tiles from TilesForView must be shaded. lod_reference_site chooses the
// level of detail, so that the two cameras of a rig see the same mesh. Thread-safe.
RenderedView RenderView(const Terrain& terrain, const FineTexture& texture, const CameraView& view,
                        const Eigen::Vector3d& lod_reference_site, const RenderSettings& settings);

}  // namespace rovernav::sim
