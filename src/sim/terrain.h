#pragma once
// Procedural Mars-analog terrain in the site frame (x east, y north, z up): self-affine fBm
// relief with craters, outcrop slabs, gravel, and rocks drawn from Golombek & Rapp's model.
// Every quantity is a pure function of (options, seed, position); the rover-scale heightfield is
// materialised in square tiles on demand and cached (LRU), so memory does not grow with the
// traverse's length.
#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "sim/rocks.h"
#include "sim/sim_options.h"

namespace rovernav::sim {

// Per-pixel classes of the label images (docs/simulator.md).
enum Label : std::uint8_t { kLabelGround = 0, kLabelRock = 1, kLabelOutcrop = 2, kLabelSky = 255 };

struct Rock {
  static constexpr int kMaxFacets = 12;
  std::int64_t id = 0;
  double x_m = 0, y_m = 0;       // centre, site frame
  double base_z_m = 0;           // ground height at the centre (the burial datum)
  double diameter_m = 0;         // long axis of the rock's cross-section at ground level
  double height_m = 0;           // top above base_z_m (the part not buried)
  double axis_ratio = 1;         // short / long horizontal axis
  double yaw_rad = 0;
  double albedo = 0.2;
  // Shape: a generating ellipsoid (semi-axes a >= b horizontal, c vertical; centre c - height
  // below the top, i.e. partly buried) cut by random tangent planes into an angular polyhedron.
  double a_m = 0, b_m = 0, c_m = 0;
  double sink_m = 0;  // how far the shape is lowered into the ground (its top ends height_m up)
  int facets = 0;
  std::array<std::array<double, 4>, kMaxFacets> planes{};  // (nx, ny, nz, d) in the rock frame, nz > 0
  double BoundingRadiusM() const { return 1.2 * a_m; }
  // Height of the rock's surface above base_z_m at (x, y); negative outside its outline.
  double SurfaceAbove(double x_m, double y_m) const;
};

struct Outcrop {
  std::int64_t id = 0;
  std::vector<std::array<double, 2>> polygon_m;  // site-frame vertices, counterclockwise
  double thickness_m = 0.1;
  double albedo = 0.3;
  bool salar = false;
  std::array<double, 4> bbox_m{};  // min x, min y, max x, max y
  bool Contains(double x_m, double y_m) const;
  double DistanceToEdgeM(double x_m, double y_m) const;
};

struct Crater {
  double x_m = 0, y_m = 0, diameter_m = 0;
};

struct TerrainTile {
  std::int64_t ix = 0, iy = 0;
  double x0_m = 0, y0_m = 0;  // south-west post
  int posts = 0;              // posts per side (cells + 1)
  double grid_m = 0;
  std::vector<float> height_m;        // (posts + 2)^2 with a one-post border
  std::vector<float> albedo;          // posts^2
  std::vector<std::uint8_t> label;    // posts^2
  std::vector<std::int32_t> rock_slot;  // posts^2: index into rock_ids, -1 none
  std::vector<std::int64_t> rock_ids;
  std::vector<std::vector<float>> radiance_mip;  // level l: ((posts-1) >> l) + 1 squared
  std::vector<std::vector<float>> height_mip;    // same layout, level 0 without border
  float min_height_m = 0, max_height_m = 0;
  bool shaded = false;
  std::uint64_t last_used = 0;

  float Height(int i, int j) const { return height_m[static_cast<std::size_t>(j + 1) * (posts + 2) + (i + 1)]; }
  int MipPosts(int level) const { return ((posts - 1) >> level) + 1; }
};

class Terrain {
 public:
  Terrain(const SimOptions& options);

  const SimOptions& options() const { return options_; }
  double tile_m() const { return tile_m_; }
  double grid_m() const { return grid_m_; }
  int max_mip_level() const { return max_mip_level_; }
  const GolombekRappModel& rock_model() const { return rock_model_; }
  std::array<double, 3> SunDirection() const { return sun_; }  // unit vector toward the sun (ENU)

  // Relief without rocks and slabs: fBm + craters + ripples.
  double GroundHeight(double x_m, double y_m) const;
  // Deterministic content of a tile cell / a crater cell (4 x 4 tiles).
  std::vector<Rock> RocksInCell(std::int64_t ix, std::int64_t iy) const;
  std::vector<Outcrop> OutcropsInCell(std::int64_t cx, std::int64_t cy) const;
  std::vector<Crater> CratersInCell(std::int64_t cx, std::int64_t cy) const;
  std::vector<Outcrop> OutcropsNear(double min_x, double min_y, double max_x, double max_y) const;

  std::int64_t TileIndex(double coordinate_m) const;

  // Makes the tiles exist with shading (and their neighbours' heights), using `threads` workers.
  // Not thread-safe against concurrent readers; call between rendering passes.
  void EnsureShaded(const std::vector<std::array<std::int64_t, 2>>& tiles, int threads);
  // nullptr when the tile has not been generated. Thread-safe for concurrent readers.
  const TerrainTile* FindTile(std::int64_t ix, std::int64_t iy) const;
  // Evicts least-recently used tiles beyond the cache size.
  void Trim();
  std::size_t TileCount() const { return tiles_.size(); }

  // Bilinear height of the full surface (rocks included) from generated tiles; -infinity where
  // the tile has not been generated.
  double SurfaceHeight(double x_m, double y_m) const;
  // The same, reusing `cache` (the last tile looked up) when (x, y) falls in it.
  double SurfaceHeight(double x_m, double y_m, const TerrainTile*& cache) const;
  // Bilinear radiance at mip `level`, nearest label / rock id. Tile must be shaded.
  struct Sample {
    float radiance = 0;
    std::uint8_t label = kLabelGround;
    std::int64_t rock_id = -1;
  };
  Sample SampleSurface(const TerrainTile& tile, double x_m, double y_m, int level) const;

 private:
  std::unique_ptr<TerrainTile> GenerateHeights(std::int64_t ix, std::int64_t iy) const;
  void Shade(TerrainTile& tile) const;
  bool InShadow(double x_m, double y_m, double z_m, double bound_z_m) const;

  SimOptions options_;
  std::uint64_t seed_;
  double tile_m_, grid_m_;
  int cells_, max_mip_level_;
  GolombekRappModel rock_model_;
  std::array<double, 3> sun_;
  std::uint64_t clock_ = 0;
  std::unordered_map<std::uint64_t, std::unique_ptr<TerrainTile>> tiles_;
};

}  // namespace rovernav::sim
