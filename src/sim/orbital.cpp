#include "sim/orbital.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "core/error.h"
#include "io/geotiff.h"
#include "geometry/geo_transform.h"
#include "sim/noise.h"
#include "sim/sensor.h"
#include "sim/truth_layout.h"

namespace rovernav::sim {

std::string SiteCrsWkt(const SiteOptions& site) {
  // SimOptions::Validate ties crs to body (utm: Earth, equirectangular: Mars), so the body picks it,
  // through the one site-CRS function the exporters use too.
  return rovernav::SiteCrsWkt(site.body, site.lat_deg, site.lon_deg);
}

namespace {

// Site-frame (x, y) of a map coordinate; the terrain is sampled there.
struct MapToSite {
  const SiteFrame& site;
  const CrsConverter& crs;
  Eigen::Vector2d operator()(double easting, double northing) const {
    Geodetic g = crs.GeodeticFromProjected(easting, northing);
    g.height_m = site.origin().height_m;
    const Eigen::Vector3d p = site.FromGeodetic(g);
    return p.head<2>();
  }
};

// Raster rows rendered together: about one terrain tile.
int BlockRows(const Terrain& terrain, const std::array<double, 6>& gt) {
  return std::max(8, static_cast<int>(terrain.tile_m() / gt[1]));
}

// Renders a raster in blocks of BlockRows rows: each block's pixels are sampled (sample(k, xy),
// k the pixel's index in the block) in column chunks of about a tile, with only that chunk's tiles
// made and the cache trimmed after it, so that memory does not grow with the raster's width; then
// write(row0, row1) stores the block.
template <typename Sample, typename Write>
void ForRowBlocks(Terrain& terrain, const MapToSite& to_site, const std::array<double, 6>& gt, int width, int height,
                  const std::array<double, 2>& misregistration_m, int threads, Sample&& sample, Write&& write) {
  const int block = BlockRows(terrain, gt);
  const GeoTransform geo(gt);
  std::vector<std::array<std::int64_t, 2>> tiles;
  for (int row0 = 0; row0 < height; row0 += block) {
    const int row1 = std::min(height, row0 + block);
    for (int c0 = 0; c0 < width; c0 += block) {
      const int c1 = std::min(width, c0 + block);
      std::vector<std::pair<std::size_t, Eigen::Vector2d>> chunk;
      tiles.clear();
      for (int r = row0; r < row1; ++r) {
        for (int c = c0; c < c1; ++c) {
          // The map shows the ground displaced by the misregistration: sample at (map - offset).
          const Eigen::Vector2d centre = geo.ProjectedOfPixel(c, r);
          const double e = centre.x() - misregistration_m[0];
          const double n = centre.y() - misregistration_m[1];
          const Eigen::Vector2d p = to_site(e, n);
          chunk.emplace_back(static_cast<std::size_t>(r - row0) * width + c, p);
          const std::array<std::int64_t, 2> key{terrain.TileIndex(p.x()), terrain.TileIndex(p.y())};
          if (std::find(tiles.begin(), tiles.end(), key) == tiles.end()) tiles.push_back(key);
        }
      }
      terrain.EnsureShaded(tiles, threads);
      for (const auto& [k, p] : chunk) sample(k, p);
      terrain.Trim();
    }
    write(row0, row1);
  }
}

}  // namespace

OrbitalSummary WriteOrbitalProducts(Terrain& terrain, const SiteFrame& site, const CrsConverter& crs,
                                    const std::array<double, 4>& box, const std::filesystem::path& orbital_dir,
                                    const std::filesystem::path& truth_dir, int threads) {
  const SimOptions& o = terrain.options();
  const OrbitalOptions& oo = o.orbital;
  // Map extent from the box corners, snapped to whole DEM posts (the ortho grid nests inside).
  double min_e = 1e300, max_e = -1e300, min_n = 1e300, max_n = -1e300;
  for (int k = 0; k < 4; ++k) {
    const Geodetic g = site.ToGeodetic(Eigen::Vector3d(box[(k & 1) ? 2 : 0], box[(k & 2) ? 3 : 1], 0));
    const Eigen::Vector2d en = crs.ProjectedFromGeodetic(g.lat_deg, g.lon_deg);
    min_e = std::min(min_e, en.x());
    max_e = std::max(max_e, en.x());
    min_n = std::min(min_n, en.y());
    max_n = std::max(max_n, en.y());
  }
  const double dem_res = oo.dem_m_per_px;
  min_e = std::floor(min_e / dem_res) * dem_res;
  max_n = std::ceil(max_n / dem_res) * dem_res;
  const int dem_w = static_cast<int>(std::ceil((max_e - min_e) / dem_res));
  const int dem_h = static_cast<int>(std::ceil((max_n - min_n) / dem_res));
  const double ortho_res = oo.ortho_m_per_px;
  const int ortho_w = static_cast<int>(std::ceil(dem_w * dem_res / ortho_res));
  const int ortho_h = static_cast<int>(std::ceil(dem_h * dem_res / ortho_res));

  OrbitalSummary summary;
  summary.crs_wkt = crs.Wkt();
  summary.ortho_width = ortho_w;
  summary.ortho_height = ortho_h;
  summary.dem_width = dem_w;
  summary.dem_height = dem_h;
  summary.ortho_geotransform = {min_e, ortho_res, 0, max_n, 0, -ortho_res};
  summary.dem_geotransform = {min_e, dem_res, 0, max_n, 0, -dem_res};
  const MapToSite to_site{site, crs};

  auto level_for = [&](double res) {
    return std::clamp(static_cast<int>(std::lround(std::log2(res / terrain.grid_m()))), 0, terrain.max_mip_level());
  };
  // Ortho + labels. DN scale: the rover cameras' reference (flat sunlit soil) at kReferenceDn.
  const double reference = terrain.options().terrain.soil_albedo *
                           ((1 - o.sun.ambient) * terrain.SunDirection()[2] + o.sun.ambient);
  {
    io::GeoTiffWriter ortho((orbital_dir / "ortho.tif").string(), ortho_w, ortho_h, CV_8UC1, summary.ortho_geotransform,
                            summary.crs_wkt);
    // The illumination, as an orthoimage's metadata gives it (io::RasterInfo reads it at ingest).
    ortho.SetMetadataItem("SUN_AZIMUTH", std::to_string(o.sun.azimuth_deg));
    ortho.SetMetadataItem("SUN_ELEVATION", std::to_string(o.sun.elevation_deg));
    io::GeoTiffWriter labels((truth_dir / kOrthoLabelsTif).string(), ortho_w, ortho_h, CV_8UC1,
                             summary.ortho_geotransform, summary.crs_wkt);
    const int level = level_for(ortho_res);
    const std::size_t block_px = static_cast<std::size_t>(ortho_w) * BlockRows(terrain, summary.ortho_geotransform);
    std::vector<double> radiance(block_px);
    std::vector<std::uint8_t> dn(block_px), lab(block_px);
    ForRowBlocks(
        terrain, to_site, summary.ortho_geotransform, ortho_w, ortho_h, oo.misregistration_m, threads,
        [&](std::size_t k, const Eigen::Vector2d& p) {
          const TerrainTile* t = terrain.FindTile(terrain.TileIndex(p.x()), terrain.TileIndex(p.y()));
          const Terrain::Sample s = terrain.SampleSurface(*t, p.x(), p.y(), level);
          radiance[k] = s.radiance;
          lab[k] = s.label;
        },
        [&](int row0, int row1) {
          // Noise in row-major order of the block, from the block's own stream.
          std::mt19937_64 rng(HashCombine(o.seed, 41, row0));
          std::normal_distribution<double> normal(0, 1);
          const int rows = row1 - row0;
          for (std::size_t k = 0; k < static_cast<std::size_t>(ortho_w) * rows; ++k) {
            double value = kReferenceDn * radiance[k] / reference;
            value *= std::max(0.0, 1 + oo.speckle_sigma * normal(rng));
            value += oo.noise_sigma_dn * normal(rng);
            dn[k] = cv::saturate_cast<std::uint8_t>(std::lround(value));
          }
          ortho.WriteRows(row0, cv::Mat(rows, ortho_w, CV_8UC1, dn.data()));
          labels.WriteRows(row0, cv::Mat(rows, ortho_w, CV_8UC1, lab.data()));
        });
  }
  {
    io::GeoTiffWriter dem((orbital_dir / "dem.tif").string(), dem_w, dem_h, CV_32FC1, summary.dem_geotransform,
                          summary.crs_wkt, -32768.0);
    const int level = level_for(dem_res * 0.5);
    std::vector<float> h(static_cast<std::size_t>(dem_w) * BlockRows(terrain, summary.dem_geotransform));
    ForRowBlocks(
        terrain, to_site, summary.dem_geotransform, dem_w, dem_h, oo.misregistration_m, threads,
        [&](std::size_t k, const Eigen::Vector2d& p) {
          const TerrainTile* t = terrain.FindTile(terrain.TileIndex(p.x()), terrain.TileIndex(p.y()));
          // Height above the body's sphere/ellipsoid: origin height + site z (curvature
          // over the scene, < 1 cm per 250 m on Mars, is neglected).
          const int posts = t->MipPosts(level);
          const double spacing = terrain.grid_m() * (1 << level);
          const double u = std::clamp((p.x() - t->x0_m) / spacing, 0.0, posts - 1 - 1e-9);
          const double v = std::clamp((p.y() - t->y0_m) / spacing, 0.0, posts - 1 - 1e-9);
          const int i = static_cast<int>(u), j = static_cast<int>(v);
          const double fu = u - i, fv = v - j;
          const std::vector<float>& m = t->height_mip[static_cast<std::size_t>(level)];
          auto at = [&](int ii, int jj) { return m[static_cast<std::size_t>(jj) * posts + ii]; };
          const double z = (1 - fv) * ((1 - fu) * at(i, j) + fu * at(i + 1, j)) +
                           fv * ((1 - fu) * at(i, j + 1) + fu * at(i + 1, j + 1));
          h[k] = static_cast<float>(site.origin().height_m + z);
        },
        [&](int row0, int row1) {
          const int rows = row1 - row0;
          dem.WriteRows(row0, cv::Mat(rows, dem_w, CV_32FC1, h.data()));
        });
  }
  return summary;
}

}  // namespace rovernav::sim
