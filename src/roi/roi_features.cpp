#include "roi/roi_features.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/robust_stats.h"
#include "geometry/geo_transform.h"

namespace rovernav::roi {
namespace {

constexpr const char* kBlockNames[] = {"grey", "rgb", "hsv", "entropy", "gabor", "blob"};

std::vector<float> Flat(const cv::Mat& m) {
  cv::Mat f;
  m.convertTo(f, CV_32F);
  f = f.reshape(1, 1);
  return {f.ptr<float>(), f.ptr<float>() + f.total()};
}

}  // namespace

std::string FeatureSetName(unsigned set) {
  std::string name;
  for (unsigned b = 0; b < kNumBlocks; ++b) {
    if (!(set & (1u << b))) continue;
    if (!name.empty()) name += '+';
    name += kBlockNames[b];
  }
  return name;
}

unsigned ParseFeatureSet(const std::string& name) {
  unsigned set = 0;
  std::stringstream in(name);
  std::string part;
  while (std::getline(in, part, '+')) {
    bool found = false;
    for (unsigned b = 0; b < kNumBlocks; ++b) {
      if (part == kBlockNames[b]) {
        set |= 1u << b;
        found = true;
      }
    }
    if (!found) return 0;
  }
  return set;
}

std::string FeatureOptions::Validate() const {
  if (patch_px < 4) return "patch_px must be >= 4";
  if (!(context >= 0)) return "context must be >= 0";
  if (min_context_px < 0) return "min_context_px must be >= 0";
  if (gabor_sigmas_px.empty() || gabor_orientations < 1 || gabor_phases_rad.empty()) return "empty Gabor bank";
  for (double s : gabor_sigmas_px)
    if (!(s > 0)) return "Gabor sigmas must be > 0";
  if (!(gabor_wavelength_per_sigma > 0)) return "gabor_wavelength_per_sigma must be > 0";
  if (ring_px < 1) return "ring_px must be >= 1";
  return "";
}

FeatureImage MakeFeatureImage(const cv::Mat& image8, const cv::Mat& entropy32) {
  FeatureImage f;
  if (image8.channels() == 1) {
    cv::cvtColor(image8, f.bgr8, cv::COLOR_GRAY2BGR);
  } else {
    f.bgr8 = image8;
  }
  if (image8.channels() == 1) {
    f.grey8 = image8;
  } else {
    cv::cvtColor(image8, f.grey8, cv::COLOR_BGR2GRAY);
  }
  f.entropy = entropy32;
  return f;
}

FeatureImage MakeFeatureImage(const cv::Mat& image8, const cv::Mat& entropy32, const cv::Mat& labels32) {
  FeatureImage f = MakeFeatureImage(image8, entropy32);
  CV_Assert(labels32.empty() || (labels32.type() == CV_32S && labels32.size() == image8.size()));
  f.labels = labels32;
  f.noise_dn = EstimateNoiseDn(f.grey8);
  return f;
}

double EstimateNoiseDn(const cv::Mat& grey8) {
  CV_Assert(grey8.type() == CV_8U);
  cv::Mat med;
  cv::medianBlur(grey8, med, 3);
  // Mean absolute difference to the 3 x 3 median (x sqrt(pi / 2) for a Gaussian); the median
  // absolute difference is 0 or 1 DN on quantised low-noise images.
  const int step = std::max(1, static_cast<int>(std::sqrt(grey8.total() / 250000.0)));
  double sum = 0;
  long long n = 0;
  for (int y = 1; y + 1 < grey8.rows; y += step) {
    const std::uint8_t* a = grey8.ptr<std::uint8_t>(y);
    const std::uint8_t* b = med.ptr<std::uint8_t>(y);
    for (int x = 1; x + 1 < grey8.cols; x += step) {
      const int d = std::abs(static_cast<int>(a[x]) - static_cast<int>(b[x]));
      if (d > 20) continue;  // edges, not noise
      sum += d;
      ++n;
    }
  }
  return std::max(0.5, n > 0 ? 1.2533 * sum / n : 0.5);
}

cv::Point2d SunDirectionPx(double sun_azimuth_deg) {
  const double a = sun_azimuth_deg * CV_PI / 180.0;
  return {std::sin(a), -std::cos(a)};  // east = +col, north = -row
}

namespace {

// The blob's and its ring's pixels, the ring's median and spread, the blob's centroid.
struct BlobPixels {
  std::vector<cv::Point> blob;
  std::vector<float> blob_values, ring_values;
  cv::Rect grown;
  cv::Point2d centroid;
  double ring_median = 0, ring_spread = 0;
};

BlobPixels CollectBlob(const FeatureImage& im, const cv::Rect& box, int label, int ring) {
  BlobPixels b;
  const cv::Rect all(0, 0, im.grey8.cols, im.grey8.rows);
  b.grown = cv::Rect(box.x - ring, box.y - ring, box.width + 2 * ring, box.height + 2 * ring) & all;
  const bool use_labels = label > 0 && !im.labels.empty();
  std::vector<float> ring_free;  // ring pixels outside every blob
  double sx = 0, sy = 0;
  for (int y = b.grown.y; y < b.grown.y + b.grown.height; ++y) {
    const std::uint8_t* g = im.grey8.ptr<std::uint8_t>(y);
    const int* l = use_labels ? im.labels.ptr<int>(y) : nullptr;
    for (int x = b.grown.x; x < b.grown.x + b.grown.width; ++x) {
      const bool in_box = box.contains(cv::Point(x, y));
      const bool in_blob = use_labels ? l[x] == label : in_box;
      if (in_blob) {
        b.blob.emplace_back(x, y);
        b.blob_values.push_back(g[x]);
        sx += x;
        sy += y;
      } else if (!in_box || use_labels) {
        b.ring_values.push_back(g[x]);
        if (!use_labels || l[x] == 0) ring_free.push_back(g[x]);
      }
    }
  }
  if (ring_free.size() >= 8) b.ring_values.swap(ring_free);
  if (b.blob.empty()) b.blob.emplace_back(box.x, box.y), b.blob_values.push_back(im.grey8.at<std::uint8_t>(box.y, box.x));
  b.centroid = {sx / b.blob.size(), sy / b.blob.size()};
  if (!b.ring_values.empty()) {
    std::vector<float> v = b.ring_values;
    const MedianAndSpread s = MedianAndMadInPlace(v);
    b.ring_median = s.median;
    b.ring_spread = s.mad_sigma;
  } else {
    b.ring_median = b.blob_values[0];
  }
  return b;
}

// Intensity moment over the grown box, sum (I - ring median) (p - centroid), per pixel and radius.
cv::Point2d IntensityMoment(const FeatureImage& im, const BlobPixels& b, double radius_px) {
  cv::Point2d m(0, 0);
  for (int y = b.grown.y; y < b.grown.y + b.grown.height; ++y) {
    const std::uint8_t* g = im.grey8.ptr<std::uint8_t>(y);
    for (int x = b.grown.x; x < b.grown.x + b.grown.width; ++x) {
      const double w = g[x] - b.ring_median;
      m.x += w * (x - b.centroid.x);
      m.y += w * (y - b.centroid.y);
    }
  }
  return m * (1.0 / (static_cast<double>(b.grown.area()) * std::max(1.0, radius_px)));
}

// Mean grey over the 3 x 3 pixels around a point (clamped to the image).
double Grey3x3(const cv::Mat& grey8, cv::Point2d p) {
  const int cx = std::clamp(static_cast<int>(std::lround(p.x)), 1, grey8.cols - 2);
  const int cy = std::clamp(static_cast<int>(std::lround(p.y)), 1, grey8.rows - 2);
  double s = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) s += grey8.at<std::uint8_t>(cy + dy, cx + dx);
  return s / 9.0;
}

}  // namespace

std::vector<float> BlobDescriptors(const FeatureImage& im, const cv::Rect& box, int label, const FeatureOptions& o) {
  const BlobPixels b = CollectBlob(im, box, label, o.ring_px);
  const double area = static_cast<double>(b.blob.size());
  const double radius = std::sqrt(area / CV_PI);
  const double noise = std::max(0.5, im.noise_dn);
  auto squash = [&](double dn) { return static_cast<float>(std::asinh(dn / (2 * noise))); };
  double mean = 0, lo = 255, hi = 0, cxx = 0, cyy = 0, cxy = 0;
  for (std::size_t i = 0; i < b.blob.size(); ++i) {
    const double v = b.blob_values[i];
    mean += v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    const double dx = b.blob[i].x - b.centroid.x, dy = b.blob[i].y - b.centroid.y;
    cxx += dx * dx;
    cyy += dy * dy;
    cxy += dx * dy;
  }
  mean /= area;
  cxx /= area;
  cyy /= area;
  cxy /= area;
  const double half_tr = 0.5 * (cxx + cyy), disc = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
  const double elongation = half_tr + disc > 1e-9 ? std::sqrt(std::max(0.0, half_tr - disc) / (half_tr + disc)) : 1.0;
  std::vector<float> d;
  d.push_back(static_cast<float>(0.5 * std::log2(area)));
  d.push_back(static_cast<float>(area / std::max(1, box.area())));
  d.push_back(static_cast<float>(elongation));
  d.push_back(squash(mean - b.ring_median));
  d.push_back(squash(lo - b.ring_median));
  d.push_back(squash(hi - b.ring_median));
  d.push_back(squash(b.ring_spread));
  // Along the shading direction s: a rock is bright on its sunlit side (+s) and casts its shadow
  // on the other (-s); noise blobs have no preferred side.
  const cv::Point2d s = im.shading_dir, t(-s.y, s.x);
  const cv::Point2d m = IntensityMoment(im, b, radius);
  d.push_back(squash(m.dot(s)));
  d.push_back(squash(std::abs(m.dot(t))));
  const double inner = 0.5 * radius, outer = radius + 1.5;
  const bool known = s.x != 0 || s.y != 0;
  d.push_back(known ? squash(Grey3x3(im.grey8, b.centroid + inner * s) - Grey3x3(im.grey8, b.centroid - inner * s)) : 0.0f);
  d.push_back(known ? squash(Grey3x3(im.grey8, b.centroid + outer * s) - Grey3x3(im.grey8, b.centroid - outer * s)) : 0.0f);
  // The DEM under the blob: a rock stands above the local ground, a noise blob does not.
  double relief_max = 0, relief_mean = 0;
  if (!im.relief_m.empty()) {
    relief_max = -1e9;
    for (const cv::Point& p : b.blob) {
      const double r = im.relief_m.at<float>(p);
      relief_max = std::max(relief_max, r);
      relief_mean += r;
    }
    relief_mean /= area;
  }
  d.push_back(static_cast<float>(std::asinh(relief_max / 0.05)));
  d.push_back(static_cast<float>(std::asinh(relief_mean / 0.05)));
  return d;
}

cv::Mat DemReliefOnImage(const cv::Mat& dem32, const std::array<double, 6>& dem_gt, const std::array<double, 6>& image_gt,
                         cv::Size image_size, int window_posts) {
  CV_Assert(dem32.type() == CV_32F && (window_posts == 3 || window_posts == 5));
  const GeoTransform dem_geo(dem_gt), image_geo(image_gt);
  cv::Mat valid = (dem32 > -1e4) & (dem32 == dem32);  // no-data posts and NaN out
  cv::Mat dem = dem32.clone();
  const double fill = cv::mean(dem32, valid)[0];
  dem.setTo(fill, ~valid);
  cv::Mat median;
  cv::medianBlur(dem, median, window_posts);  // float median: 3 or 5 only
  cv::Mat relief = dem - median;
  relief.setTo(0, ~valid);
  // Image pixel centre -> map -> DEM post index (both by pixel centres, geometry/geo_transform.h).
  cv::Mat map_x(image_size, CV_32F), map_y(image_size, CV_32F);
  for (int r = 0; r < image_size.height; ++r) {
    float* mx = map_x.ptr<float>(r);
    float* my = map_y.ptr<float>(r);
    for (int c = 0; c < image_size.width; ++c) {
      const Eigen::Vector2d en = image_geo.ProjectedOfPixel(c, r);
      const Eigen::Vector2d post = dem_geo.PixelOfProjected(en.x(), en.y());
      mx[c] = static_cast<float>(post.x());
      my[c] = static_cast<float>(post.y());
    }
  }
  cv::Mat out;
  cv::remap(relief, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

namespace {

// The Gabor bank of a FeatureOptions as pooled kernels, built once per thread (it was rebuilt for every ROI).
const std::vector<cv::Mat>& GaborBank(const FeatureOptions& o) {
  struct Cache {
    std::vector<double> sigmas, phases;
    int orientations = -1;
    double wavelength = 0;
    std::vector<cv::Mat> kernels;
  };
  thread_local Cache cache;
  if (cache.sigmas != o.gabor_sigmas_px || cache.phases != o.gabor_phases_rad ||
      cache.orientations != o.gabor_orientations || cache.wavelength != o.gabor_wavelength_per_sigma) {
    cache.sigmas = o.gabor_sigmas_px;
    cache.phases = o.gabor_phases_rad;
    cache.orientations = o.gabor_orientations;
    cache.wavelength = o.gabor_wavelength_per_sigma;
    cache.kernels.clear();
    for (double sigma : o.gabor_sigmas_px) {
      const int k = 2 * static_cast<int>(std::ceil(2.5 * sigma)) + 1;
      for (int t = 0; t < o.gabor_orientations; ++t) {
        const double theta = CV_PI * t / o.gabor_orientations;
        for (double phase : o.gabor_phases_rad) {
          const cv::Mat g = cv::getGaborKernel(cv::Size(k, k), sigma, theta, o.gabor_wavelength_per_sigma * sigma,
                                               1.0, phase, CV_32F);
          // The response pooled 2 x 2 (INTER_AREA to half size) equals this kernel convolved with
          // the 2 x 2 mean, evaluated every second pixel: (k + 1) x (k + 1).
          cv::Mat pooled_kernel = cv::Mat::zeros(k + 1, k + 1, CV_32F);
          for (int dy = 0; dy <= 1; ++dy)
            for (int dx = 0; dx <= 1; ++dx) pooled_kernel(cv::Rect(dx, dy, k, k)) += 0.25f * g;
          cache.kernels.push_back(pooled_kernel);
        }
      }
    }
  }
  return cache.kernels;
}

}  // namespace

RoiFeatures ExtractFeatures(const FeatureImage& image, const cv::Rect& box, const FeatureOptions& o, int label) {
  const int gx = std::max(o.min_context_px, static_cast<int>(std::lround(o.context * box.width)));
  const int gy = std::max(o.min_context_px, static_cast<int>(std::lround(o.context * box.height)));
  const cv::Rect grown = cv::Rect(box.x - gx, box.y - gy, box.width + 2 * gx, box.height + 2 * gy) &
                         cv::Rect(0, 0, image.bgr8.cols, image.bgr8.rows);
  const cv::Size patch(o.patch_px, o.patch_px);
  const int interp_bgr = grown.width > o.patch_px ? cv::INTER_AREA : cv::INTER_LINEAR;
  cv::Mat bgr, grey, hsv, entropy;
  cv::resize(image.bgr8(grown), bgr, patch, 0, 0, interp_bgr);
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::resize(image.entropy(grown), entropy, patch, 0, 0, interp_bgr);

  RoiFeatures f;
  f.blocks[0] = Flat(grey);
  f.blocks[1] = Flat(bgr);
  f.blocks[2] = Flat(hsv);
  f.blocks[3] = Flat(entropy);
  // 3.2.1: Gabor responses over sigma, theta and phase on the zero-mean grey patch.
  cv::Mat g32;
  grey.convertTo(g32, CV_32F, 1.0 / 255.0);
  g32 -= cv::mean(g32)[0];
  std::vector<float>& gabor = f.blocks[4];
  // Pooled 2 x 2: the bank has 16 filters, full-resolution responses would swamp the PCA. The
  // same as filter2D (reflected border) then INTER_AREA to half size, computed only where pooled.
  const std::vector<cv::Mat>& bank = GaborBank(o);
  const int half = o.patch_px / 2;
  int max_r = 0;
  for (const cv::Mat& kernel : bank) max_r = std::max(max_r, (kernel.rows - 1) / 2);
  cv::Mat padded;
  cv::copyMakeBorder(g32, padded, max_r, max_r + 1, max_r, max_r + 1, cv::BORDER_REFLECT);
  // Even and odd columns apart, so that the inner loop runs over contiguous pooled outputs.
  cv::Mat cols[2];
  for (int parity = 0; parity < 2; ++parity) {
    cols[parity].create(padded.rows, (padded.cols + 1 - parity) / 2, CV_32F);
    for (int y = 0; y < padded.rows; ++y) {
      const float* src = padded.ptr<float>(y);
      float* dst = cols[parity].ptr<float>(y);
      for (int x = parity, k = 0; x < padded.cols; x += 2, ++k) dst[k] = src[x];
    }
  }
  std::vector<float> out(static_cast<std::size_t>(half) * half);
  for (const cv::Mat& kernel : bank) {
    const int ks = kernel.rows, r = (ks - 1) / 2, off = max_r - r;
    std::fill(out.begin(), out.end(), 0.0f);
    for (int a = 0; a < ks; ++a) {
      const float* kp = kernel.ptr<float>(a);
      for (int b = 0; b < ks; ++b) {
        const float w = kp[b];
        const int x0 = b + off;  // column of output j: 2 j + x0
        const cv::Mat& c = cols[x0 & 1];
        const int k0 = x0 >> 1;
        for (int i = 0; i < half; ++i) {
          const float* pp = c.ptr<float>(2 * i + a + off) + k0;
          float* o = out.data() + static_cast<std::size_t>(i) * half;
          for (int j = 0; j < half; ++j) o[j] += w * pp[j];
        }
      }
    }
    gabor.insert(gabor.end(), out.begin(), out.end());
  }
  if (!image.grey8.empty()) f.blocks[5] = BlobDescriptors(image, box, label, o);
  return f;
}

std::vector<float> Concatenate(const RoiFeatures& features, unsigned set, const std::vector<float>& block_scales,
                               const std::vector<float>& blob_dim_scales) {
  std::vector<float> out;
  for (unsigned b = 0; b < kNumBlocks; ++b) {
    if (!(set & (1u << b))) continue;
    const float s = b < block_scales.size() ? block_scales[b] : 1.0f;
    const std::vector<float>& block = features.blocks[b];
    const bool per_dim = b == 5 && blob_dim_scales.size() == block.size();
    for (std::size_t i = 0; i < block.size(); ++i) out.push_back(block[i] * s * (per_dim ? blob_dim_scales[i] : 1.0f));
  }
  return out;
}

}  // namespace rovernav::roi
