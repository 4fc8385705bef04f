#include "sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "sim/noise.h"

namespace rovernav::sim {

namespace {

constexpr int kTextureSize = 1024;
constexpr double kNearM = 0.05;

// Gaussian blur of a periodic tile (OpenCV's filters do not take BORDER_WRAP).
void PeriodicBlur(cv::Mat& m, double sigma) {
  const int pad = static_cast<int>(std::ceil(4 * sigma)) + 1;
  cv::Mat padded;
  cv::copyMakeBorder(m, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
  cv::GaussianBlur(padded, padded, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  padded(cv::Rect(pad, pad, m.cols, m.rows)).copyTo(m);
}

}  // namespace

FineTexture::FineTexture(const SimOptions& options, const std::array<double, 3>& sun)
    : texel_m_(0.0015),
      contrast_ground_(0.6 + 0.8 * options.terrain.gravel_fraction),
      contrast_rock_(0.8) {
  std::mt19937_64 rng(HashCombine(options.seed, 99));
  std::normal_distribution<float> normal(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = kTextureSize;
  cv::Mat height(n, n, CV_32F), albedo(n, n, CV_32F);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      height.at<float>(j, i) = normal(rng);
      albedo.at<float>(j, i) = normal(rng);
    }
  // Sand grains: blurred white noise (periodic borders through wrap-around).
  PeriodicBlur(height, 0.8);
  PeriodicBlur(albedo, 1.2);
  height *= 0.4f;  // texels of height
  albedo *= 0.25f;
  albedo += 1.0f;
  // Millimetre pebbles: small domes with their own albedo.
  const int pebbles = 5000;
  for (int k = 0; k < pebbles; ++k) {
    const double cx = u(rng) * n, cy = u(rng) * n;
    const double r = 1.5 + 4.0 * u(rng) * u(rng);
    const float tone = static_cast<float>(1.0 + 0.5 * (2 * u(rng) - 1));
    for (int dy = -static_cast<int>(r) - 1; dy <= static_cast<int>(r) + 1; ++dy)
      for (int dx = -static_cast<int>(r) - 1; dx <= static_cast<int>(r) + 1; ++dx) {
        const int i = static_cast<int>(cx) + dx, j = static_cast<int>(cy) + dy;
        const double ddx = i + 0.5 - cx, ddy = j + 0.5 - cy;
        const double q = 1 - (ddx * ddx + ddy * ddy) / (r * r);
        if (q <= 0) continue;
        const int wi = ((i % n) + n) % n, wj = ((j % n) + n) % n;
        const float h = static_cast<float>(0.8 * r * std::sqrt(q));
        if (h > height.at<float>(wj, wi)) {
          height.at<float>(wj, wi) = h;
          albedo.at<float>(wj, wi) = tone;
        }
      }
  }
  // Pre-shade under the sun (texture rows run north->south: v grows southward, like an image).
  const double ambient = options.sun.ambient;
  const double flat = ambient + (1 - ambient) * sun[2];
  cv::Mat factor(n, n, CV_32F);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double gx = 0.5 * (height.at<float>(j, (i + 1) % n) - height.at<float>(j, (i + n - 1) % n));
      const double gy = 0.5 * (height.at<float>((j + n - 1) % n, i) - height.at<float>((j + 1) % n, i));
      const double norm = std::sqrt(gx * gx + gy * gy + 1);
      const double cos_i = std::max(0.0, (-gx * sun[0] - gy * sun[1] + sun[2]) / norm);
      factor.at<float>(j, i) = static_cast<float>(albedo.at<float>(j, i) * (ambient + (1 - ambient) * cos_i) / flat);
    }
  factor /= cv::mean(factor)[0];
  levels_.push_back(factor);
  while (levels_.back().cols > 4) {
    cv::Mat half;
    cv::resize(levels_.back(), half, cv::Size(levels_.back().cols / 2, levels_.back().rows / 2), 0, 0, cv::INTER_AREA);
    levels_.push_back(half);
  }
}

float FineTexture::Lookup(double u, double v, double footprint_texels) const {
  const double level_f = std::log2(std::max(1.0, footprint_texels));
  const int level = static_cast<int>(level_f);
  if (level >= static_cast<int>(levels_.size()) - 1) return 1.0f;
  const cv::Mat& m = levels_[static_cast<std::size_t>(level)];
  const double scale = 1.0 / (1 << level);
  const double x = u * scale - 0.5, y = v * scale - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const int n = m.cols;
  const int i0 = ((static_cast<int>(static_cast<std::int64_t>(fx) % n)) + n) % n;
  const int j0 = ((static_cast<int>(static_cast<std::int64_t>(fy) % n)) + n) % n;
  const int i1 = (i0 + 1) % n, j1 = (j0 + 1) % n;
  const double a = x - fx, b = y - fy;
  const double value = (1 - b) * ((1 - a) * m.at<float>(j0, i0) + a * m.at<float>(j0, i1)) +
                       b * ((1 - a) * m.at<float>(j1, i0) + a * m.at<float>(j1, i1));
  // Fade toward the mean between levels so the texture never pops.
  const double fade = std::clamp(static_cast<double>(levels_.size()) - 2 - level_f, 0.0, 1.0);
  return static_cast<float>(1 + fade * (value - 1));
}

float FineTexture::Factor(double x, double y, double z, double footprint_m, std::uint8_t label) const {
  if (label == kLabelSky) return 1.0f;
  const double fp = footprint_m / texel_m_;
  if (label == kLabelRock) {
    // Rock: the tile's mottling plus fine grain (footprint floored so the pebbles blur away).
    const double f = Lookup((x + 0.7 * z) / texel_m_, -(y - 0.7 * z) / texel_m_, std::max(fp, 4.0));
    return static_cast<float>(std::max(0.2, 1 + contrast_rock_ * (f - 1)));
  }
  // Texture v runs south, so the pre-shaded sun direction matches the site frame.
  const double f1 = Lookup(x / texel_m_, -y / texel_m_, fp);
  const double f2 = Lookup((x + 11.3) / (2.63 * texel_m_), -(y - 7.1) / (2.63 * texel_m_), fp / 2.63);
  const double c = label == kLabelOutcrop ? 0.5 * contrast_ground_ : contrast_ground_;
  return static_cast<float>(std::max(0.2, 1 + c * (f1 * f2 - 1)));
}

std::vector<std::array<std::int64_t, 2>> TilesForView(const Terrain& terrain, const CameraView& view,
                                                      double max_range_m) {
  const PinholeIntrinsics& in = view.intrinsics;
  const Eigen::Matrix3d R = view.T_site_camera.linear();
  const Eigen::Vector3d c = view.T_site_camera.translation();
  // Horizontal bearings of the rays along the image border bound the visible wedge.
  const Eigen::Vector3d forward = R.col(2);
  const double yaw = std::atan2(forward.y(), forward.x());
  double half_wedge = 0;
  bool sees_down = false;
  for (int k = 0; k <= 40; ++k) {
    const double t = k / 40.0;
    const std::array<Eigen::Vector2d, 4> border{Eigen::Vector2d(t * (in.width - 1), 0),
                                                Eigen::Vector2d(t * (in.width - 1), in.height - 1),
                                                Eigen::Vector2d(0, t * (in.height - 1)),
                                                Eigen::Vector2d(in.width - 1, t * (in.height - 1))};
    for (const Eigen::Vector2d& px : border) {
      const Eigen::Vector3d ray = R * Eigen::Vector3d((px.x() - in.cx) / in.fx, (px.y() - in.cy) / in.fy, 1);
      if (std::hypot(ray.x(), ray.y()) < 1e-6) {
        sees_down = true;
        continue;
      }
      double d = std::atan2(ray.y(), ray.x()) - yaw;
      d = std::remainder(d, 2 * M_PI);
      half_wedge = std::max(half_wedge, std::abs(d));
    }
  }
  half_wedge = sees_down ? M_PI : std::min(M_PI, half_wedge + 0.2);
  const double tile = terrain.tile_m();
  std::vector<std::array<std::int64_t, 2>> tiles;
  const std::int64_t x0 = terrain.TileIndex(c.x() - max_range_m), x1 = terrain.TileIndex(c.x() + max_range_m);
  const std::int64_t y0 = terrain.TileIndex(c.y() - max_range_m), y1 = terrain.TileIndex(c.y() + max_range_m);
  for (std::int64_t iy = y0; iy <= y1; ++iy) {
    for (std::int64_t ix = x0; ix <= x1; ++ix) {
      const double bx0 = static_cast<double>(ix) * tile, by0 = static_cast<double>(iy) * tile;
      const double nx = std::clamp(c.x(), bx0, bx0 + tile), ny = std::clamp(c.y(), by0, by0 + tile);
      const double nearest = std::hypot(nx - c.x(), ny - c.y());
      if (nearest > max_range_m) continue;
      bool inside = nearest < 1.0;
      for (int k = 0; k < 4 && !inside; ++k) {
        const double px = bx0 + (k & 1) * tile - c.x(), py = by0 + (k >> 1) * tile - c.y();
        inside = std::abs(std::remainder(std::atan2(py, px) - yaw, 2 * M_PI)) <= half_wedge;
      }
      if (!inside) {
        // The wedge may pass between the corners: test its two edges against the box.
        for (double side : {-half_wedge, 0.0, half_wedge}) {
          const double dx = std::cos(yaw + side), dy = std::sin(yaw + side);
          double t_enter = 0, t_exit = max_range_m;
          for (int axis = 0; axis < 2; ++axis) {
            const double o = axis == 0 ? c.x() : c.y(), d = axis == 0 ? dx : dy;
            const double lo = axis == 0 ? bx0 : by0, hi = lo + tile;
            if (std::abs(d) < 1e-12) {
              if (o < lo || o > hi) t_enter = t_exit + 1;
              continue;
            }
            double ta = (lo - o) / d, tb = (hi - o) / d;
            if (ta > tb) std::swap(ta, tb);
            t_enter = std::max(t_enter, ta);
            t_exit = std::min(t_exit, tb);
          }
          inside = inside || t_enter <= t_exit;
        }
      }
      if (inside) tiles.push_back({ix, iy});
    }
  }
  return tiles;
}

namespace {

struct ScreenVertex {
  float u, v, inv_z;
  bool valid;
};

class ZBuffer {
 public:
  ZBuffer(int width, int height) : w_(width), h_(height), depth_(static_cast<std::size_t>(width) * height, 0.f),
                                   level_(static_cast<std::size_t>(width) * height, 0) {}

  // Perspective-correct: 1/z is affine in screen space for a planar triangle.
  void Triangle(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, std::uint8_t level) {
    const float area = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
    if (std::abs(area) < 1e-9f) return;
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.u, b.u, c.u}))));
    const int x1 = std::min(w_ - 1, static_cast<int>(std::floor(std::max({a.u, b.u, c.u}))));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.v, b.v, c.v}))));
    const int y1 = std::min(h_ - 1, static_cast<int>(std::floor(std::max({a.v, b.v, c.v}))));
    if (x0 > x1 || y0 > y1) return;
    const float inv_area = 1.0f / area;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const float px = static_cast<float>(x), py = static_cast<float>(y);
        const float w0 = ((c.u - b.u) * (py - b.v) - (c.v - b.v) * (px - b.u)) * inv_area;
        const float w1 = ((a.u - c.u) * (py - c.v) - (a.v - c.v) * (px - c.u)) * inv_area;
        const float w2 = 1.0f - w0 - w1;
        if (w0 < -1e-5f || w1 < -1e-5f || w2 < -1e-5f) continue;
        const float inv_z = w0 * a.inv_z + w1 * b.inv_z + w2 * c.inv_z;
        const std::size_t k = static_cast<std::size_t>(y) * w_ + x;
        if (inv_z > depth_[k]) {  // stores 1/z: larger is nearer, 0 is empty
          depth_[k] = inv_z;
          level_[k] = level;
        }
      }
    }
  }
  float InvDepth(int x, int y) const { return depth_[static_cast<std::size_t>(y) * w_ + x]; }
  std::uint8_t Level(int x, int y) const { return level_[static_cast<std::size_t>(y) * w_ + x]; }

 private:
  int w_, h_;
  std::vector<float> depth_;
  std::vector<std::uint8_t> level_;
};

}  // namespace

RenderedView RenderView(const Terrain& terrain, const FineTexture& texture, const CameraView& view,
                        const Eigen::Vector3d& lod_reference_site, const RenderSettings& settings) {
  const PinholeIntrinsics& in = view.intrinsics;
  const Rigid3d T_camera_site = view.T_site_camera.inverse();
  const Eigen::Matrix3f R = T_camera_site.linear().cast<float>();
  const Eigen::Vector3f t = T_camera_site.translation().cast<float>();
  const float fx = static_cast<float>(in.fx), fy = static_cast<float>(in.fy);
  const float cx = static_cast<float>(in.cx), cy = static_cast<float>(in.cy);
  ZBuffer zbuffer(in.width, in.height);
  std::vector<ScreenVertex> row_a, row_b;
  for (const auto& key : TilesForView(terrain, view, settings.max_range_m)) {
    const TerrainTile* tile = terrain.FindTile(key[0], key[1]);
    if (tile == nullptr) continue;
    const double tile_m = terrain.tile_m();
    const double nx = std::clamp(lod_reference_site.x(), tile->x0_m, tile->x0_m + tile_m);
    const double ny = std::clamp(lod_reference_site.y(), tile->y0_m, tile->y0_m + tile_m);
    const double nearest = std::max(0.1, std::hypot(nx - lod_reference_site.x(), ny - lod_reference_site.y()));
    // The coarsest level whose cells still span at most lod_pixels_per_cell pixels.
    int level = 0;
    while (level < terrain.max_mip_level() &&
           terrain.grid_m() * (2 << level) * in.fx / nearest <= settings.lod_pixels_per_cell)
      ++level;
    const int step = 1 << level;
    const int posts = tile->MipPosts(level);
    auto project_row = [&](int j, std::vector<ScreenVertex>& row) {
      row.resize(static_cast<std::size_t>(posts));
      for (int i = 0; i < posts; ++i) {
        const Eigen::Vector3f p_site(static_cast<float>(tile->x0_m + i * step * tile->grid_m),
                                     static_cast<float>(tile->y0_m + j * step * tile->grid_m),
                                     tile->Height(i * step, j * step));
        const Eigen::Vector3f p = R * p_site + t;
        ScreenVertex& s = row[static_cast<std::size_t>(i)];
        s.valid = p.z() > kNearM && p.norm() < settings.max_range_m;
        if (!s.valid) continue;
        s.inv_z = 1.0f / p.z();
        s.u = fx * p.x() * s.inv_z + cx;
        s.v = fy * p.y() * s.inv_z + cy;
        // Far outside the image: mark invalid to keep triangles small.
        if (s.u < -0.5f * in.width || s.u > 1.5f * in.width || s.v < -0.5f * in.height || s.v > 1.5f * in.height)
          s.valid = false;
      }
    };
    project_row(0, row_a);
    for (int j = 1; j < posts; ++j) {
      project_row(j, row_b);
      for (int i = 0; i + 1 < posts; ++i) {
        const ScreenVertex &a = row_a[i], &b = row_a[i + 1], &c = row_b[i], &d = row_b[i + 1];
        if (a.valid && b.valid && d.valid) zbuffer.Triangle(a, b, d, static_cast<std::uint8_t>(level));
        if (a.valid && d.valid && c.valid) zbuffer.Triangle(a, d, c, static_cast<std::uint8_t>(level));
      }
      std::swap(row_a, row_b);
    }
  }

  // Deferred shading.
  RenderedView out;
  out.radiance.create(in.height, in.width, CV_32F);
  out.depth_m.create(in.height, in.width, CV_32F);
  out.label.create(in.height, in.width, CV_8U);
  if (settings.keep_rock_ids) out.rock_id.assign(static_cast<std::size_t>(in.width) * in.height, -1);
  const Eigen::Matrix3d R_site_cam = view.T_site_camera.linear();
  const Eigen::Vector3d t_site_cam = view.T_site_camera.translation();
  const Eigen::Vector3d sun(settings.sun_direction[0], settings.sun_direction[1], settings.sun_direction[2]);
  const TerrainTile* cached = nullptr;
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const float inv_z = zbuffer.InvDepth(u, v);
      const Eigen::Vector3d ray((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
      if (inv_z <= 0) {
        // Sky: brighter toward the horizon and around the sun (dusty forward scattering).
        const Eigen::Vector3d dir = (R_site_cam * ray).normalized();
        const double elevation = std::asin(std::clamp(dir.z(), -1.0, 1.0));
        const double toward_sun = std::max(0.0, dir.dot(sun));
        out.radiance.at<float>(v, u) = static_cast<float>(
            settings.sky_radiance * (0.75 + 0.35 * std::exp(-std::max(0.0, elevation) / 0.2) +
                                     0.6 * std::pow(toward_sun, 8)));
        out.depth_m.at<float>(v, u) = 0;
        out.label.at<std::uint8_t>(v, u) = kLabelSky;
        continue;
      }
      const double z = 1.0 / inv_z;
      const Eigen::Vector3d p = R_site_cam * (ray * z) + t_site_cam;
      const std::int64_t ix = terrain.TileIndex(p.x()), iy = terrain.TileIndex(p.y());
      if (cached == nullptr || cached->ix != ix || cached->iy != iy) cached = terrain.FindTile(ix, iy);
      Terrain::Sample s;
      if (cached != nullptr && cached->shaded) s = terrain.SampleSurface(*cached, p.x(), p.y(), zbuffer.Level(u, v));
      const double footprint = z / in.fx * ray.norm() * settings.footprint_scale;
      out.radiance.at<float>(v, u) = s.radiance * texture.Factor(p.x(), p.y(), p.z(), footprint, s.label);
      out.depth_m.at<float>(v, u) = static_cast<float>(z);
      out.label.at<std::uint8_t>(v, u) = s.label;
      if (s.rock_id >= 0) ++out.rock_pixels[s.rock_id];
      if (settings.keep_rock_ids) out.rock_id[static_cast<std::size_t>(v) * in.width + u] = s.rock_id;
    }
  }
  return out;
}

}  // namespace rovernav::sim
