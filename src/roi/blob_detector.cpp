#include "roi/blob_detector.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/robust_stats.h"

namespace rovernav::roi {

std::string BlobDetectorOptions::Validate() const {
  if (two_sigma_window_px < 3 || two_sigma_window_px % 2 == 0) return "two_sigma_window_px must be odd and >= 3";
  if (two_sigma_min_count < 0 || two_sigma_min_count >= two_sigma_window_px * two_sigma_window_px)
    return "two_sigma_min_count must be in [0, window^2)";
  if (hessian_sigmas_px.empty()) return "hessian_sigmas_px is empty";
  for (double s : hessian_sigmas_px)
    if (!(s > 0)) return "hessian sigmas must be > 0";
  if (!(hessian_n_sigma > 0)) return "hessian_n_sigma must be > 0";
  if (entropy_window_px < 3 || entropy_window_px % 2 == 0) return "entropy_window_px must be odd and >= 3";
  if (entropy_bins < 2 || entropy_bins > 256) return "entropy_bins must be in [2, 256]";
  if (!(entropy_n_sigma > 0)) return "entropy_n_sigma must be > 0";
  if (min_blob_area_px <= 0 && !(pixel_scale_m > 0)) return "pixel_scale_m must be > 0";
  if (!(min_blob_side_m >= 0)) return "min_blob_side_m must be >= 0";
  if (!(split_blob_side_m >= 0)) return "split_blob_side_m must be >= 0";
  if (split_blob_side_m > 0 && !(pixel_scale_m > 0)) return "split_blob_side_m needs pixel_scale_m > 0";
  if (!(split_core_max_sigma_px > 0)) return "split_core_max_sigma_px must be > 0";
  if (split_blob_side_m > 0 && !HasSplitCoreScale())
    return "split_core_max_sigma_px is below every Hessian scale: the split would find no core";
  if (max_blob_area_px < 0) return "max_blob_area_px must be >= 0";
  return "";
}

bool BlobDetectorOptions::HasSplitCoreScale() const {
  return std::any_of(hessian_sigmas_px.begin(), hessian_sigmas_px.end(),
                     [&](double s) { return s <= split_core_max_sigma_px; });
}

cv::Mat TwoSigmaFilter(const cv::Mat& grey32, int window_px, int min_count) {
  CV_Assert(grey32.type() == CV_32F);
  const int r = window_px / 2;
  cv::Mat mean, sq;
  cv::boxFilter(grey32, mean, CV_32F, cv::Size(window_px, window_px), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::sqrBoxFilter(grey32, sq, CV_32F, cv::Size(window_px, window_px), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::Mat padded;
  cv::copyMakeBorder(grey32, padded, r, r, r, r, cv::BORDER_REFLECT);
  cv::Mat out(grey32.size(), CV_32F);
  for (int y = 0; y < grey32.rows; ++y) {
    const float* m = mean.ptr<float>(y);
    const float* s2 = sq.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < grey32.cols; ++x) {
      const float mu = m[x];
      const float sigma = std::sqrt(std::max(0.0f, s2[x] - mu * mu));
      const float lo = mu - 2 * sigma, hi = mu + 2 * sigma;
      float sum_in = 0, sum_nb = 0;
      int count_in = 0;
      for (int dy = -r; dy <= r; ++dy) {
        const float* p = padded.ptr<float>(y + r + dy) + x + r;
        for (int dx = -r; dx <= r; ++dx) {
          const float v = p[dx];
          if (v >= lo && v <= hi) {
            sum_in += v;
            ++count_in;
          }
          if ((dx != 0 || dy != 0) && std::abs(dx) <= 1 && std::abs(dy) <= 1) sum_nb += v;
        }
      }
      o[x] = count_in > min_count ? sum_in / count_in : sum_nb / 8.0f;
    }
  }
  return out;
}

cv::Mat LocalEntropy(const cv::Mat& grey8, int window_px, int bins) {
  CV_Assert(grey8.type() == CV_8U);
  const int r = window_px / 2;
  const int n = window_px * window_px;
  // H = log2 N - (1/N) sum c_i log2 c_i, updated per count change (Eq. 1 with p = c / N).
  std::vector<double> c_log_c(static_cast<std::size_t>(n) + 1, 0.0);
  for (int c = 1; c <= n; ++c) c_log_c[static_cast<std::size_t>(c)] = c * std::log2(static_cast<double>(c));
  cv::Mat q;
  if (bins == 256) {
    q = grey8;
  } else {
    grey8.convertTo(q, CV_8U, bins / 256.0);
  }
  cv::Mat padded;
  cv::copyMakeBorder(q, padded, r, r, r, r, cv::BORDER_REFLECT);
  cv::Mat out(grey8.size(), CV_32F);
  std::vector<int> hist(256);
  const double log_n = std::log2(static_cast<double>(n));
  for (int y = 0; y < grey8.rows; ++y) {
    std::fill(hist.begin(), hist.end(), 0);
    double sum = 0;
    auto add = [&](int v, int delta) {
      int& c = hist[static_cast<std::size_t>(v)];
      sum -= c_log_c[static_cast<std::size_t>(c)];
      c += delta;
      sum += c_log_c[static_cast<std::size_t>(c)];
    };
    for (int dy = 0; dy < window_px; ++dy) {
      const std::uint8_t* p = padded.ptr<std::uint8_t>(y + dy);
      for (int dx = 0; dx < window_px; ++dx) add(p[dx], 1);
    }
    float* o = out.ptr<float>(y);
    for (int x = 0; x < grey8.cols; ++x) {
      if (x > 0) {
        for (int dy = 0; dy < window_px; ++dy) {
          const std::uint8_t* p = padded.ptr<std::uint8_t>(y + dy);
          add(p[x - 1], -1);
          add(p[x - 1 + window_px], 1);
        }
      }
      o[x] = static_cast<float>(log_n - sum / n);
    }
  }
  return out;
}

namespace {

// The centre and spread of a distribution: median and 1.4826 MAD when robust (large outcrop
// edges would otherwise inflate sigma and hide small rocks), else mean and standard deviation.
void MeanStd(const cv::Mat& m, bool robust, double* mean, double* stddev) {
  if (!robust) {
    cv::Scalar mu, sd;
    cv::meanStdDev(m, mu, sd);
    *mean = mu[0];
    *stddev = sd[0];
    return;
  }
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  std::vector<float> v(c.ptr<float>(), c.ptr<float>() + c.total());
  const std::size_t stride = std::max<std::size_t>(1, v.size() / 200000);  // a subsample is enough
  std::vector<float> s;
  for (std::size_t i = 0; i < v.size(); i += stride) s.push_back(v[i]);
  const MedianAndSpread spread = MedianAndMadInPlace(s);
  *mean = spread.median;
  *stddev = spread.mad_sigma;
}

}  // namespace

cv::Mat HessianBlobMask(const cv::Mat& grey32, const std::vector<double>& sigmas_px, double n_sigma, bool robust,
                        cv::Mat* dark_out, cv::Mat* fine_out, double fine_max_sigma_px) {
  CV_Assert(grey32.type() == CV_32F);
  cv::Mat mask = cv::Mat::zeros(grey32.size(), CV_8U);
  cv::Mat dark_all = cv::Mat::zeros(grey32.size(), CV_8U);
  cv::Mat fine;  // only when asked for
  if (fine_out) fine = cv::Mat::zeros(grey32.size(), CV_8U);
  for (double sigma : sigmas_px) {
    // Gaussian derivatives: smooth, then central differences; scale-normalised by sigma^2 (3.1.2).
    cv::Mat g, dxx, dyy, dxy;
    const int ksize = 2 * static_cast<int>(std::ceil(3 * sigma)) + 1;
    cv::GaussianBlur(grey32, g, cv::Size(ksize, ksize), sigma, sigma, cv::BORDER_REFLECT);
    cv::Sobel(g, dxx, CV_32F, 2, 0, 3, sigma * sigma / 4.0, 0, cv::BORDER_REFLECT);
    cv::Sobel(g, dyy, CV_32F, 0, 2, 3, sigma * sigma / 4.0, 0, cv::BORDER_REFLECT);
    cv::Sobel(g, dxy, CV_32F, 1, 1, 3, sigma * sigma / 4.0, 0, cv::BORDER_REFLECT);
    cv::Mat l1(grey32.size(), CV_32F), l2(grey32.size(), CV_32F);
    for (int y = 0; y < grey32.rows; ++y) {
      const float* a = dxx.ptr<float>(y);
      const float* b = dyy.ptr<float>(y);
      const float* c = dxy.ptr<float>(y);
      float* e1 = l1.ptr<float>(y);
      float* e2 = l2.ptr<float>(y);
      for (int x = 0; x < grey32.cols; ++x) {
        const float half_tr = 0.5f * (a[x] + b[x]);
        const float disc = std::sqrt(0.25f * (a[x] - b[x]) * (a[x] - b[x]) + c[x] * c[x]);
        e1[x] = half_tr + disc;  // larger
        e2[x] = half_tr - disc;  // smaller
      }
    }
    double m1, s1, m2, s2;
    MeanStd(l1, robust, &m1, &s1);
    MeanStd(l2, robust, &m2, &s2);
    // Dark blob: both eigenvalues positive, the smaller one beyond the upper 2 sigma of its
    // distribution; bright blob: both negative, the larger one below the lower bound.
    cv::Mat dark = (l2 > m2 + n_sigma * s2) & (l2 > 0);
    cv::Mat bright = (l1 < m1 - n_sigma * s1) & (l1 < 0);
    mask |= dark | bright;
    dark_all |= dark;
    if (fine_out && sigma <= fine_max_sigma_px) fine |= dark | bright;
  }
  if (dark_out) *dark_out = dark_all;
  if (fine_out) *fine_out = fine;
  return mask;
}

cv::Mat FillHoles(const cv::Mat& mask8) {
  cv::Mat padded;
  cv::copyMakeBorder(mask8, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::Mat flood = padded.clone();
  cv::floodFill(flood, cv::Point(0, 0), 255);
  cv::Mat holes;
  cv::bitwise_not(flood, holes);
  cv::Mat filled = padded | holes;
  return filled(cv::Rect(1, 1, mask8.cols, mask8.rows)).clone();
}

std::vector<Blob> ConnectedBlobs(const cv::Mat& mask8, int min_area_px, int max_area_px, cv::Mat* labels_out) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask8, labels, stats, centroids, 8, CV_32S);
  std::vector<int> remap(static_cast<std::size_t>(n), 0);
  std::vector<Blob> blobs;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area_px || (max_area_px > 0 && area > max_area_px)) continue;
    Blob b;
    b.label = static_cast<int>(blobs.size()) + 1;
    remap[static_cast<std::size_t>(i)] = b.label;
    b.box = cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                     stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    b.area_px = area;
    b.centroid_px = cv::Point2d(centroids.at<double>(i, 0), centroids.at<double>(i, 1));
    blobs.push_back(b);
  }
  cv::Mat relabelled(labels.size(), CV_32S);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    int* o = relabelled.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) o[x] = remap[static_cast<std::size_t>(l[x])];
  }
  for (Blob& b : blobs) {
    const cv::Mat one = relabelled(b.box) == b.label;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(one, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    std::size_t best = 0;
    for (std::size_t c = 1; c < contours.size(); ++c)
      if (contours[c].size() > contours[best].size()) best = c;
    if (!contours.empty())
      for (const cv::Point& p : contours[best]) b.polygon_px.emplace_back(p.x + b.box.x, p.y + b.box.y);
  }
  if (labels_out) *labels_out = relabelled;
  return blobs;
}

namespace {

// Appends the components of part_mask to d as new blobs (labels after the existing ones).
void AppendComponents(const cv::Mat& part_mask, int min_area, int max_area, BlobDetection* d) {
  cv::Mat part_labels;
  std::vector<Blob> part = ConnectedBlobs(part_mask, min_area, max_area, &part_labels);
  const int offset = static_cast<int>(d->blobs.size());
  for (int r = 0; r < part_labels.rows; ++r) {
    const int* in = part_labels.ptr<int>(r);
    int* out = d->labels.ptr<int>(r);
    for (int c = 0; c < part_labels.cols; ++c)
      if (in[c] > 0) out[c] = in[c] + offset;
  }
  for (Blob& b : part) {
    b.label += offset;
    d->blobs.push_back(std::move(b));
  }
}

// Blobs larger than split_area_px replaced by the fine-scale cores inside them and the rest of
// their pixels (each as components of its own); the other blobs keep their order, renumbered.
void SplitLargeBlobs(const cv::Mat& fine_mask, int split_area_px, int min_area, int max_area, BlobDetection* d) {
  std::vector<char> split(d->blobs.size() + 1, 0);
  bool any = false;
  for (const Blob& b : d->blobs) {
    if (b.area_px > split_area_px) split[static_cast<std::size_t>(b.label)] = any = true;
  }
  if (!any) return;
  cv::Mat region(d->labels.size(), CV_8U, cv::Scalar(0));
  std::vector<int> renumbered(d->blobs.size() + 1, 0);
  std::vector<Blob> kept;
  for (Blob& b : d->blobs) {
    if (split[static_cast<std::size_t>(b.label)]) continue;
    renumbered[static_cast<std::size_t>(b.label)] = static_cast<int>(kept.size()) + 1;
    b.label = static_cast<int>(kept.size()) + 1;
    kept.push_back(std::move(b));
  }
  for (int r = 0; r < d->labels.rows; ++r) {
    int* l = d->labels.ptr<int>(r);
    std::uint8_t* m = region.ptr<std::uint8_t>(r);
    for (int c = 0; c < d->labels.cols; ++c) {
      if (l[c] <= 0) continue;
      if (split[static_cast<std::size_t>(l[c])]) m[c] = 255;
      l[c] = renumbered[static_cast<std::size_t>(l[c])];
    }
  }
  d->blobs = std::move(kept);
  // Cores, then the rest of the split blobs a pixel away from them (so that neither merges back).
  const cv::Mat core = fine_mask & region;
  cv::Mat core_grown;
  cv::dilate(core, core_grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  AppendComponents(core, min_area, max_area, d);
  AppendComponents(region & ~core_grown, min_area, max_area, d);
}

}  // namespace

BlobDetection DetectBlobs(const cv::Mat& image8, const BlobDetectorOptions& options) {
  return DetectBlobs(image8, options, cv::Mat(), cv::Mat());
}

BlobDetection DetectBlobs(const cv::Mat& image8, const BlobDetectorOptions& options, const cv::Mat& extra_candidates,
                          const cv::Mat& gate) {
  CV_Assert(image8.depth() == CV_8U);
  cv::Mat grey8;
  if (image8.channels() == 3) {
    cv::cvtColor(image8, grey8, cv::COLOR_BGR2GRAY);
  } else {
    grey8 = image8;
  }
  BlobDetection d;
  cv::Mat grey32;
  grey8.convertTo(grey32, CV_32F);
  d.filtered = TwoSigmaFilter(grey32, options.two_sigma_window_px, options.two_sigma_min_count);
  cv::Mat dark, fine;  // fine: the cores that --split-blobs-m keeps of a large blob
  const bool split = options.split_blob_side_m > 0;
  cv::Mat mask = HessianBlobMask(d.filtered, options.hessian_sigmas_px, options.hessian_n_sigma,
                                 options.robust_statistics, &dark, split ? &fine : nullptr,
                                 options.split_core_max_sigma_px);
  cv::Mat filtered8;
  d.filtered.convertTo(filtered8, CV_8U);
  d.entropy = LocalEntropy(filtered8, options.entropy_window_px, options.entropy_bins);
  if (options.use_entropy) {
    double mean, stddev;
    MeanStd(d.entropy, options.robust_statistics, &mean, &stddev);
    mask |= d.entropy > mean + options.entropy_n_sigma * stddev;  // 3.1.3: OR of the two
  }
  if (!extra_candidates.empty()) mask |= extra_candidates;
  const int min_area =
      options.min_blob_area_px > 0
          ? options.min_blob_area_px
          : std::max(1, static_cast<int>(std::lround(std::pow(options.min_blob_side_m / options.pixel_scale_m, 2))));
  if (options.separate_dark_blobs) {
    // Dark blobs (rocks and their shadows) stay their own components instead of being filled
    // into the bright region around them (rocks on a salar): the bright/entropy mask loses them.
    cv::Mat dark_filled = options.fill_holes ? FillHoles(dark) : dark;
    if (!gate.empty()) dark_filled &= gate;
    cv::Mat dark_grown;
    cv::dilate(dark_filled, dark_grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
    cv::Mat rest = mask & ~dark_grown;
    if (options.fill_holes) rest = FillHoles(rest) & ~dark_grown;
    if (!gate.empty()) rest &= gate;
    cv::Mat dark_labels, rest_labels;
    std::vector<Blob> dark_blobs = ConnectedBlobs(dark_filled, min_area, options.max_blob_area_px, &dark_labels);
    std::vector<Blob> rest_blobs = ConnectedBlobs(rest, min_area, options.max_blob_area_px, &rest_labels);
    const int offset = static_cast<int>(dark_blobs.size());
    for (Blob& b : rest_blobs) b.label += offset;
    rest_labels.setTo(0, rest_labels == 0);
    cv::Mat shifted = rest_labels + offset;
    shifted.setTo(0, rest_labels == 0);
    d.labels = dark_labels.clone();
    shifted.copyTo(d.labels, shifted > 0);
    d.blobs = std::move(dark_blobs);
    d.blobs.insert(d.blobs.end(), rest_blobs.begin(), rest_blobs.end());
    d.workload.components = static_cast<int>(d.blobs.size());
  } else {
    if (options.fill_holes) mask = FillHoles(mask);
    if (!gate.empty()) mask &= gate;
    cv::Mat all_labels;
    d.workload.components = cv::connectedComponents(mask, all_labels, 8, CV_32S) - 1;
    d.blobs = ConnectedBlobs(mask, min_area, options.max_blob_area_px, &d.labels);
  }
  if (split && options.HasSplitCoreScale()) {
    const int split_area = static_cast<int>(std::lround(std::pow(options.split_blob_side_m / options.pixel_scale_m, 2)));
    SplitLargeBlobs(fine, split_area, min_area, options.max_blob_area_px, &d);
  }
  d.mask = d.labels > 0;
  d.workload.pixels = static_cast<long long>(grey8.total());
  d.workload.scales = static_cast<int>(options.hessian_sigmas_px.size());
  d.workload.blobs = static_cast<int>(d.blobs.size());
  return d;
}

}  // namespace rovernav::roi

namespace rovernav::roi {

int TruthClassOfBlob(const cv::Mat& labels8, const cv::Mat& blob_labels32, const Blob& blob, double rock_share) {
  CV_Assert(labels8.type() == CV_8U && blob_labels32.type() == CV_32S && labels8.size() == blob_labels32.size());
  std::array<int, 3> counts{};
  for (int y = blob.box.y; y < blob.box.y + blob.box.height; ++y) {
    const std::uint8_t* l = labels8.ptr<std::uint8_t>(y);
    const int* b = blob_labels32.ptr<int>(y);
    for (int x = blob.box.x; x < blob.box.x + blob.box.width; ++x) {
      if (b[x] != blob.label || l[x] > 2) continue;
      ++counts[l[x]];
    }
  }
  return CoverageClass(counts, rock_share);
}

int CoverageClass(const std::array<int, 3>& counts, double rock_share) {
  const int total = counts[0] + counts[1] + counts[2];
  if (total == 0) return 0;
  if (counts[1] >= rock_share * total) return 1;
  if (2 * counts[2] >= total) return 2;
  return 0;
}

double EquivalentDiameterPx(const Blob& blob) { return std::sqrt(4.0 * blob.area_px / CV_PI); }

ShadowShift MeasureShadowShift(const cv::Mat& truth_labels8, const BlobDetection& detection, const cv::Point2d& sun_dir_px,
                               int rock_label) {
  CV_Assert(truth_labels8.type() == CV_8U && truth_labels8.size() == detection.labels.size());
  cv::Mat footprints, stats, centroids;
  cv::connectedComponentsWithStats(truth_labels8 == rock_label, footprints, stats, centroids, 8, CV_32S);
  const cv::Point2d across_dir(sun_dir_px.y, -sun_dir_px.x);
  std::vector<double> along, across;
  std::map<int, int> overlap;
  for (const Blob& blob : detection.blobs) {
    if (TruthClassOfBlob(truth_labels8, detection.labels, blob) != rock_label) continue;
    overlap.clear();
    for (int y = blob.box.y; y < blob.box.y + blob.box.height; ++y) {
      const int* b = detection.labels.ptr<int>(y);
      const int* f = footprints.ptr<int>(y);
      for (int x = blob.box.x; x < blob.box.x + blob.box.width; ++x) {
        if (b[x] == blob.label && f[x] > 0) ++overlap[f[x]];
      }
    }
    const auto best = std::max_element(overlap.begin(), overlap.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    if (best == overlap.end() || 2 * best->second < stats.at<int>(best->first, cv::CC_STAT_AREA)) continue;
    const cv::Point2d d = blob.centroid_px - cv::Point2d(centroids.at<double>(best->first, 0), centroids.at<double>(best->first, 1));
    const double diameter_px = EquivalentDiameterPx(blob);
    along.push_back(-d.dot(sun_dir_px) / diameter_px);
    across.push_back(d.dot(across_dir) / diameter_px);
  }
  ShadowShift out;
  out.rocks = static_cast<int>(along.size());
  if (!along.empty()) {
    out.along_per_diameter = MedianInPlace(along);
    out.across_per_diameter = MedianInPlace(across);
  }
  return out;
}

cv::Point2d ShadowCorrectedCentroid(const Blob& blob, const cv::Point2d& sun_dir_px, double along_per_diameter) {
  return blob.centroid_px + along_per_diameter * EquivalentDiameterPx(blob) * sun_dir_px;
}

}  // namespace rovernav::roi
