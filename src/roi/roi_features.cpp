#include "roi/roi_features.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace rovernav::roi {
namespace {

constexpr const char* kBlockNames[] = {"grey", "rgb", "hsv", "entropy", "gabor"};

std::vector<float> Flat(const cv::Mat& m) {
  cv::Mat f;
  m.convertTo(f, CV_32F);
  f = f.reshape(1, 1);
  return {f.ptr<float>(), f.ptr<float>() + f.total()};
}

}  // namespace

std::string FeatureSetName(unsigned set) {
  std::string name;
  for (unsigned b = 0; b < 5; ++b) {
    if (set & (1u << b)) name += (name.empty() ? "" : "+") + std::string(kBlockNames[b]);
  }
  return name;
}

unsigned ParseFeatureSet(const std::string& name) {
  unsigned set = 0;
  std::stringstream in(name);
  std::string part;
  while (std::getline(in, part, '+')) {
    bool found = false;
    for (unsigned b = 0; b < 5; ++b) {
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
  return "";
}

FeatureImage MakeFeatureImage(const cv::Mat& image8, const cv::Mat& entropy32) {
  FeatureImage f;
  if (image8.channels() == 1) {
    cv::cvtColor(image8, f.bgr8, cv::COLOR_GRAY2BGR);
  } else {
    f.bgr8 = image8;
  }
  f.entropy = entropy32;
  return f;
}

RoiFeatures ExtractFeatures(const FeatureImage& image, const cv::Rect& box, const FeatureOptions& o) {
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
  for (double sigma : o.gabor_sigmas_px) {
    const int k = 2 * static_cast<int>(std::ceil(2.5 * sigma)) + 1;
    for (int t = 0; t < o.gabor_orientations; ++t) {
      const double theta = CV_PI * t / o.gabor_orientations;
      for (double phase : o.gabor_phases_rad) {
        const cv::Mat kernel =
            cv::getGaborKernel(cv::Size(k, k), sigma, theta, o.gabor_wavelength_per_sigma * sigma, 1.0, phase, CV_32F);
        cv::Mat response;
        cv::filter2D(g32, response, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
        // Pooled 2 x 2: the bank has 16 filters, full-resolution responses would swamp the PCA.
        cv::Mat pooled;
        cv::resize(response, pooled, cv::Size(o.patch_px / 2, o.patch_px / 2), 0, 0, cv::INTER_AREA);
        const std::vector<float> flat = Flat(pooled);
        gabor.insert(gabor.end(), flat.begin(), flat.end());
      }
    }
  }
  return f;
}

std::vector<float> Concatenate(const RoiFeatures& features, unsigned set, const std::vector<float>& block_scales) {
  std::vector<float> out;
  for (unsigned b = 0; b < 5; ++b) {
    if (!(set & (1u << b))) continue;
    const float s = b < block_scales.size() ? block_scales[b] : 1.0f;
    for (float v : features.blocks[b]) out.push_back(v * s);
  }
  return out;
}

}  // namespace rovernav::roi
