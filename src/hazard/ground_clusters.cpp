// Ground-relative clusters of the obstacle detector (not in 001_e93c7ad28761889e.txt, which takes
// Eq. 4 over a whole segmented box): the local ground under every point, single-linkage clusters
// of the points above it, and the 2.2.3 candidates of the clusters and of each box's ground. One
// clusterer per point back-end: on points (corners, few) and on cells (dense, many).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/robust_stats.h"
#include "core/union_find.h"
#include "hazard/detector_steps.h"

namespace rovernav::hazard {

double ElevationThresholdM(const DetectorOptions::Clusters& options, double range_m, double camera_height_m,
                           double focal_times_baseline_px_m) {
  const double vertical_error_m =
      range_m * std::max(0.0, camera_height_m) * options.elevation_noise_px / focal_times_baseline_px_m;
  return std::max(options.min_elevation_m, options.elevation_sigmas * vertical_error_m);
}

namespace detail {
namespace {

// --- corner path: clusters of points ---

// The link distance of a point at its depth (stereo depth error grows as Z^2).
double LinkM(const DetectorOptions::Clusters& o, double depth_m) {
  return o.link_m + o.link_per_m2 * depth_m * depth_m;
}

// The frame's robust ground plane z = a x + b y + c: least squares, then refits on the points not
// more than 3 cm above it (drops the obstacles), 4 times.
Eigen::Vector3d RobustGroundPlane(const std::vector<StereoPoint>& points) {
  const int n = static_cast<int>(points.size());
  std::vector<char> use(n, 1);
  double z_lowest = 1e300;
  for (const StereoPoint& p : points) z_lowest = std::min(z_lowest, p.p_site.z());
  Eigen::Vector3d plane(0, 0, z_lowest);
  for (int iteration = 0; iteration < 5; ++iteration) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    int used = 0;
    for (int i = 0; i < n; ++i) {
      if (!use[i]) continue;
      const Eigen::Vector3d a(points[i].p_site.x(), points[i].p_site.y(), 1.0);
      ata += a * a.transpose();
      atb += a * points[i].p_site.z();
      ++used;
    }
    if (used < 3 || std::abs(ata.determinant()) < 1e-9) break;
    plane = ata.ldlt().solve(atb);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& q = points[i].p_site;
      use[i] = q.z() - (plane.x() * q.x() + plane.y() * q.y() + plane.z()) <= 0.03;
    }
  }
  return plane;
}

// The points' indices sorted by site x, and each point's rank in that order: the sweeps over
// horizontal neighbourhoods.
struct ByX {
  std::vector<int> order, rank;
};

ByX SortByX(const std::vector<StereoPoint>& points) {
  const int n = static_cast<int>(points.size());
  ByX x{std::vector<int>(n), std::vector<int>(n)};
  for (int i = 0; i < n; ++i) x.order[i] = i;
  std::sort(x.order.begin(), x.order.end(),
            [&](int a, int b) { return points[a].p_site.x() < points[b].p_site.x(); });
  for (int r = 0; r < n; ++r) x.rank[x.order[r]] = r;
  return x;
}

// Local ground under every point: the ground_percentile of the z of the points within
// ground_radius_m (widened by the depth error like the links), else the plane's z.
std::vector<double> LocalGroundOfPoints(const std::vector<StereoPoint>& points, const std::vector<double>& link_m,
                                        const Eigen::Vector3d& plane, const ByX& x, const DetectorOptions::Clusters& o) {
  const int n = static_cast<int>(points.size());
  std::vector<double> ground(n), zs;
  for (int i = 0; i < n; ++i) {
    const double radius = o.ground_radius_m + link_m[i] - o.link_m;
    const Eigen::Vector2d xy = points[i].p_site.head<2>();
    zs.clear();
    for (int r = x.rank[i]; r >= 0 && points[x.order[r]].p_site.x() >= xy.x() - radius; --r) {
      if ((points[x.order[r]].p_site.head<2>() - xy).norm() <= radius) zs.push_back(points[x.order[r]].p_site.z());
    }
    for (int r = x.rank[i] + 1; r < n && points[x.order[r]].p_site.x() <= xy.x() + radius; ++r) {
      if ((points[x.order[r]].p_site.head<2>() - xy).norm() <= radius) zs.push_back(points[x.order[r]].p_site.z());
    }
    const Eigen::Vector3d& q = points[i].p_site;
    const double plane_z = plane.x() * q.x() + plane.y() * q.y() + plane.z();
    if (static_cast<int>(zs.size()) < o.ground_min_points) {
      ground[i] = plane_z;
    } else {
      ground[i] = QuantileInPlace(zs, o.ground_percentile, QuantileRank::kFloor);
    }
  }
  return ground;
}

// Single-linkage clusters of the elevated points over horizontal distance (point i links within
// link_m[i]); clusters[root] holds the members of the set rooted at `root` (most are empty).
std::vector<std::vector<int>> LinkElevatedPoints(const std::vector<StereoPoint>& points, const std::vector<double>& link_m,
                                                 const std::vector<char>& elevated, const ByX& x,
                                                 const DetectorOptions::Clusters& o) {
  const int n = static_cast<int>(points.size());
  UnionFind sets(n);
  const double max_link =
      std::max(n > 0 ? *std::max_element(link_m.begin(), link_m.end()) : 0.0, o.same_box_link_m);
  for (int r = 0; r < n; ++r) {
    const int i = x.order[r];
    if (!elevated[i]) continue;
    for (int s = r + 1; s < n && points[x.order[s]].p_site.x() - points[i].p_site.x() <= max_link; ++s) {
      const int j = x.order[s];
      if (!elevated[j]) continue;
      double limit = std::max(link_m[i], link_m[j]);
      if (points[i].box == points[j].box) limit = std::max(limit, o.same_box_link_m);
      if ((points[i].p_site.head<2>() - points[j].p_site.head<2>()).norm() <= limit) sets.Union(i, j);
    }
  }
  std::vector<std::vector<int>> clusters(n);
  for (int i = 0; i < n; ++i) {
    if (elevated[i]) clusters[sets.Find(i)].push_back(i);
  }
  return clusters;
}

// The candidates of the clusters, per box (the box holding most of a cluster's points): a box
// with one cluster gives the paper's one candidate over all its points, with the ground-relative
// height; a box with several (a rock among gravel, the far band) one candidate per cluster.
// Returns which boxes gave a candidate.
std::vector<char> CornerClusterCandidates(const StereoRig& rig, const std::vector<BoxMatch>& matches,
                                          const std::vector<StereoPoint>& points, const std::vector<double>& ground,
                                          const std::vector<std::vector<int>>& clusters, const DetectorOptions& o,
                                          FrameDetections& out) {
  std::vector<std::vector<std::pair<std::vector<StereoPoint>, double>>> clusters_of_box(matches.size());
  for (const std::vector<int>& members : clusters) {
    if (static_cast<int>(members.size()) < o.clusters.min_points) continue;
    std::vector<StereoPoint> cluster;
    std::vector<double> grounds;
    std::vector<int> votes(matches.size(), 0);
    for (int i : members) {
      cluster.push_back(points[i]);
      grounds.push_back(ground[i]);
      ++votes[points[i].box];
    }
    const double ground_z = MedianInPlace(grounds);
    const int box = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
    clusters_of_box[box].emplace_back(std::move(cluster), ground_z);
  }
  std::vector<char> has_cluster(matches.size(), 0);
  for (std::size_t b = 0; b < matches.size(); ++b) {
    if (clusters_of_box[b].size() == 1) {
      std::vector<StereoPoint> box_points;
      for (const StereoPoint& p : points) {
        if (p.box == static_cast<int>(b)) box_points.push_back(p);
      }
      ObstacleCandidate c;
      if (MakeCandidate(box_points, matches[b], clusters_of_box[b][0].second, false, MinPoints(o, false), o,
                        rig.left.fy, &c)) {
        out.candidates.push_back(c);
        has_cluster[b] = 1;
        continue;
      }
    }
    for (const auto& [cluster, ground_z] : clusters_of_box[b]) {
      ObstacleCandidate c;
      if (MakeCandidate(cluster, matches[b], ground_z, true, MinPoints(o, true), o, rig.left.fy, &c)) {
        out.candidates.push_back(c);
        has_cluster[b] = 1;
      }
    }
  }
  return has_cluster;
}

// --- dense path: clusters of cells ---

struct Cell {
  int ix, iy;
  std::vector<int> members;
  double z_median = 0, depth_m = 0, ground_z = 0;
};

// The points binned into cells of side g in the site frame over their extent.
struct CellGrid {
  double g = 0, x_min = 0, y_min = 0;
  int nx = 0, ny = 0;
  std::vector<int> cell_of_point;
  std::vector<int> cell_index;  // [iy * nx + ix] -> index into cells, -1 where empty
  std::vector<Cell> cells;
  int At(int ix, int iy) const { return cell_index[static_cast<std::size_t>(iy) * nx + ix]; }
};

CellGrid BinIntoCells(const std::vector<StereoPoint>& points, double g) {
  const int n = static_cast<int>(points.size());
  CellGrid grid;
  grid.g = g;
  double x_min = 1e300, y_min = 1e300, x_max = -1e300, y_max = -1e300;
  for (const StereoPoint& p : points) {
    x_min = std::min(x_min, p.p_site.x());
    y_min = std::min(y_min, p.p_site.y());
    x_max = std::max(x_max, p.p_site.x());
    y_max = std::max(y_max, p.p_site.y());
  }
  grid.x_min = x_min;
  grid.y_min = y_min;
  grid.nx = static_cast<int>((x_max - x_min) / g) + 1;
  grid.ny = static_cast<int>((y_max - y_min) / g) + 1;
  grid.cell_of_point.resize(n);
  grid.cell_index.assign(static_cast<std::size_t>(grid.nx) * grid.ny, -1);
  for (int i = 0; i < n; ++i) {
    const int ix = static_cast<int>((points[i].p_site.x() - x_min) / g);
    const int iy = static_cast<int>((points[i].p_site.y() - y_min) / g);
    int& c = grid.cell_index[static_cast<std::size_t>(iy) * grid.nx + ix];
    if (c < 0) {
      c = static_cast<int>(grid.cells.size());
      grid.cells.push_back({ix, iy, {}});
    }
    grid.cells[c].members.push_back(i);
    grid.cell_of_point[i] = c;
  }
  std::vector<double> zs;
  for (Cell& cell : grid.cells) {
    zs.clear();
    double depth_sum = 0;
    for (int i : cell.members) {
      zs.push_back(points[i].p_site.z());
      depth_sum += points[i].p_left.norm();
    }
    cell.z_median = QuantileInPlace(zs, 0.5);
    cell.depth_m = depth_sum / cell.members.size();
  }
  return grid;
}

// Local ground of every cell: the ground_percentile of the median z of the cells within
// ground_radius_m (widened by the stereo depth error), as the corner path's per-point ground.
// (The cells' 10th percentile instead: the same f1_5 on tenerife s1, 2 cm high on the rotated
// rig's test box.) Evaluated once per block of kBlock x kBlock cells, around the block's centre
// cell with the radius of the first of its cells met (the ground varies little over 15 cm; per
// cell this step took 2/3 of the detector's time).
void SetCellGrounds(CellGrid& grid, const DetectorOptions::Clusters& o) {
  constexpr int kBlock = 3;
  const int nx = grid.nx, ny = grid.ny;
  const int nbx = (nx + kBlock - 1) / kBlock, nby = (ny + kBlock - 1) / kBlock;
  std::vector<double> block_ground(static_cast<std::size_t>(nbx) * nby, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> zs;
  for (Cell& cell : grid.cells) {
    double& ground = block_ground[static_cast<std::size_t>(cell.iy / kBlock) * nbx + cell.ix / kBlock];
    if (std::isnan(ground)) {
      const int cx = std::min(nx - 1, cell.ix / kBlock * kBlock + kBlock / 2);
      const int cy = std::min(ny - 1, cell.iy / kBlock * kBlock + kBlock / 2);
      const double radius = o.ground_radius_m + LinkM(o, cell.depth_m) - o.link_m;
      const int reach = static_cast<int>(radius / grid.g);
      zs.clear();
      for (int iy = std::max(0, cy - reach); iy <= std::min(ny - 1, cy + reach); ++iy) {
        for (int ix = std::max(0, cx - reach); ix <= std::min(nx - 1, cx + reach); ++ix) {
          const int c = grid.At(ix, iy);
          if (c < 0 || (ix - cx) * (ix - cx) + (iy - cy) * (iy - cy) > reach * reach) continue;
          zs.push_back(grid.cells[c].z_median);
        }
      }
      ground = QuantileInPlace(zs, o.ground_percentile);  // zs holds at least the cell itself
    }
    cell.ground_z = ground;
  }
}

// Elevated cells linked within the cluster distance (union-find). The link is an ellipse:
// LinkM(depth) along the camera's ray, where the depth error grows as Z^2, but only link_m plus a
// few pixels' footprint across it, where the error is a pixel's. (Isotropic, far rocks merged
// with each other and with the ground's noise into clusters metres long whose centroid lay on none
// of them.)
UnionFind LinkElevatedCells(const CellGrid& grid, const std::vector<char>& cell_elevated,
                            const Eigen::Vector2d& camera_xy, double fx_px, const DetectorOptions::Clusters& o) {
  const double g = grid.g;
  UnionFind sets(static_cast<int>(grid.cells.size()));
  for (std::size_t a = 0; a < grid.cells.size(); ++a) {
    if (!cell_elevated[a]) continue;
    const Cell& cell = grid.cells[a];
    const double along_m = LinkM(o, cell.depth_m);
    const Eigen::Vector2d ray =
        Eigen::Vector2d(grid.x_min + (cell.ix + 0.5) * g, grid.y_min + (cell.iy + 0.5) * g) - camera_xy;
    // A cell within the link of the camera has no ray direction to speak of: a circle there.
    const double across_m =
        ray.norm() > along_m ? std::min(along_m, o.link_m + o.link_across_px * cell.depth_m / fx_px) : along_m;
    const Eigen::Vector2d along_dir = ray.norm() > 0 ? Eigen::Vector2d(ray.normalized()) : Eigen::Vector2d::UnitX();
    const int reach = static_cast<int>(along_m / g);
    for (int iy = std::max(0, cell.iy - reach); iy <= std::min(grid.ny - 1, cell.iy + reach); ++iy) {
      for (int ix = std::max(0, cell.ix - reach); ix <= std::min(grid.nx - 1, cell.ix + reach); ++ix) {
        const int b = grid.At(ix, iy);
        if (b < 0 || !cell_elevated[b]) continue;
        const Eigen::Vector2d offset = g * Eigen::Vector2d(ix - cell.ix, iy - cell.iy);
        const double along = offset.dot(along_dir) / along_m;
        const double across = (offset.x() * along_dir.y() - offset.y() * along_dir.x()) / across_m;
        if (along * along + across * across > 1 + 1e-9) continue;
        sets.Union(static_cast<int>(a), b);
      }
    }
  }
  return sets;
}

// One candidate per cluster, attached to the box holding most of its points (or, outside every
// box, to the box of its pixels with no NCC peak); the height is the height_quantile of the
// cluster's Zw above the median local ground under it. Returns which boxes gave a candidate.
std::vector<char> DenseClusterCandidates(const StereoRig& rig, const std::vector<BoxMatch>& matches,
                                         const std::vector<StereoPoint>& points, const CellGrid& grid,
                                         const std::vector<std::vector<int>>& clusters, const DetectorOptions& o,
                                         FrameDetections& out) {
  std::vector<char> has_cluster(matches.size(), 0);
  std::vector<int> votes(matches.size() + 1, 0);  // [0]: outside every box
  const int fewest_points = o.dense.min_points_range_m > 0 ? o.dense.min_points_far : o.dense.min_points;
  for (const std::vector<int>& members : clusters) {
    if (static_cast<int>(members.size()) < fewest_points) continue;
    std::vector<StereoPoint> cluster;
    std::vector<double> grounds, disparities;
    std::fill(votes.begin(), votes.end(), 0);
    cv::Rect pixels;
    for (int i : members) {
      cluster.push_back(points[i]);
      grounds.push_back(grid.cells[grid.cell_of_point[i]].ground_z);
      disparities.push_back(points[i].disparity_px);
      ++votes[points[i].box + 1];
      const cv::Rect px(points[i].u_px, static_cast<int>(points[i].v_px), 1, 1);
      pixels = pixels.empty() ? px : (pixels | px);
    }
    const int min_points = DenseClusterMinPoints(cluster, static_cast<int>(cluster.size()) - votes[0], o.dense);
    if (static_cast<int>(cluster.size()) < min_points) continue;
    const int box = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin()) - 1;
    BoxMatch own;
    if (box < 0) {
      own.box = pixels;
      own.box_right = pixels - cv::Point(static_cast<int>(QuantileInPlace(disparities, 0.5)), 0);
    }
    ObstacleCandidate c;
    if (MakeCandidate(cluster, box < 0 ? own : matches[box], QuantileInPlace(grounds, 0.5), true, min_points, o,
                      rig.left.fy, &c)) {
      out.candidates.push_back(c);
      if (box >= 0) has_cluster[box] = 1;
    }
  }
  return has_cluster;
}

}  // namespace

void CornerClusters(const StereoRig& rig, const std::vector<BoxMatch>& matches, const std::vector<StereoPoint>& points,
                    const DetectorOptions& o, FrameDetections& out) {
  const int n = static_cast<int>(points.size());
  if (n == 0) return;
  const ByX x = SortByX(points);
  std::vector<double> link_m(n);
  for (int i = 0; i < n; ++i) link_m[i] = LinkM(o.clusters, points[i].p_left.norm());
  const std::vector<double> ground = LocalGroundOfPoints(points, link_m, RobustGroundPlane(points), x, o.clusters);
  std::vector<char> elevated(n);
  for (int i = 0; i < n; ++i) elevated[i] = points[i].p_site.z() - ground[i] > o.clusters.min_elevation_m;
  const std::vector<char> has_cluster = CornerClusterCandidates(
      rig, matches, points, ground, LinkElevatedPoints(points, link_m, elevated, x, o.clusters), o, out);
  // The ground points of each box without a cluster: one low candidate (Eq. 11 frees its cells),
  // height = its highest point above the local ground. Boxes with clusters give only those, one
  // candidate per obstacle as the paper's one per box.
  std::vector<std::vector<int>> ground_of_box(matches.size());
  for (int i = 0; i < n; ++i) {
    if (!elevated[i]) ground_of_box[points[i].box].push_back(i);
  }
  for (std::size_t b = 0; b < matches.size(); ++b) {
    if (has_cluster[b]) continue;
    std::vector<StereoPoint> box_points;
    double highest = -1e300, at_ground = 0;
    for (int i : ground_of_box[b]) {
      box_points.push_back(points[i]);
      if (points[i].p_site.z() - ground[i] > highest) {
        highest = points[i].p_site.z() - ground[i];
        at_ground = ground[i];
      }
    }
    ObstacleCandidate c;
    if (!box_points.empty() &&
        MakeCandidate(box_points, matches[b], at_ground, false, MinPoints(o, false), o, rig.left.fy, &c)) {
      c.height_m = std::max(0.0, highest);
      out.candidates.push_back(c);
    }
  }
}

void DenseClusters(const StereoRig& rig, const DenseStereo& stereo, const std::vector<BoxMatch>& matches,
                   const std::vector<StereoPoint>& points, const Eigen::Vector2d& camera_xy, const DetectorOptions& o,
                   FrameDetections& out) {
  const int n = static_cast<int>(points.size());
  if (n == 0) return;
  CellGrid grid = BinIntoCells(points, o.clusters.cell_m);
  SetCellGrounds(grid, o.clusters);
  // Elevated points: higher than ElevationThresholdM above their cell's ground.
  std::vector<char> elevated(n, 0), cell_elevated(grid.cells.size(), 0);
  const double camera_height_m = stereo.ground_plane.camera_height_m;
  const double fb = stereo.rect.fx * stereo.rect.baseline_m;
  for (int i = 0; i < n; ++i) {
    elevated[i] = points[i].p_site.z() - grid.cells[grid.cell_of_point[i]].ground_z >
                  ElevationThresholdM(o.clusters, points[i].p_left.norm(), camera_height_m, fb);
    if (elevated[i]) cell_elevated[grid.cell_of_point[i]] = 1;
  }
  UnionFind sets = LinkElevatedCells(grid, cell_elevated, camera_xy, rig.left.fx, o.clusters);
  std::vector<std::vector<int>> clusters(grid.cells.size());
  for (int i = 0; i < n; ++i) {
    if (elevated[i]) clusters[sets.Find(grid.cell_of_point[i])].push_back(i);
  }
  const std::vector<char> has_cluster = DenseClusterCandidates(rig, matches, points, grid, clusters, o, out);
  // The ground points of each box without a cluster: one low candidate (Eq. 11 frees its cells).
  std::vector<std::vector<StereoPoint>> ground_of_box(matches.size());
  std::vector<double> highest(matches.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    const int b = points[i].box;
    if (b < 0 || elevated[i] || has_cluster[b]) continue;
    ground_of_box[b].push_back(points[i]);
    highest[b] = std::max(highest[b], points[i].p_site.z() - grid.cells[grid.cell_of_point[i]].ground_z);
  }
  for (std::size_t b = 0; b < matches.size(); ++b) {
    ObstacleCandidate c;
    if (!ground_of_box[b].empty() &&
        MakeCandidate(ground_of_box[b], matches[b], 0.0, false, MinPoints(o, false), o, rig.left.fy, &c)) {
      c.height_m = highest[b];
      out.candidates.push_back(c);
    }
  }
}

}  // namespace detail
}  // namespace rovernav::hazard
