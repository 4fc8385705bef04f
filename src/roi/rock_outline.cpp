#include "roi/rock_outline.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace rovernav::roi {

std::string RockOutlineOptions::Validate() const {
  if (merge_px < 0) return "merge_px must be >= 0";
  if (!(grow >= 0)) return "grow must be >= 0";
  if (min_grow_px < 1) return "min_grow_px must be >= 1";
  if (iterations < 1) return "iterations must be >= 1";
  if (!(max_window_share > 0 && max_window_share <= 1)) return "max_window_share must be in (0, 1]";
  return "";
}

cv::Mat OutlineRocks(const cv::Mat& bgr8, const cv::Mat& seeds8, const RockOutlineOptions& o) {
  if (const std::string p = o.Validate(); !p.empty()) throw InputError("rock outline options: " + p);
  CV_Assert(bgr8.type() == CV_8UC3 && seeds8.type() == CV_8U && seeds8.size() == bgr8.size());
  const cv::Mat seeds = seeds8 != 0;
  cv::Mat out = seeds.clone();
  cv::Mat grouped = seeds;
  if (o.merge_px > 0)
    cv::dilate(seeds, grouped, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * o.merge_px + 1, 2 * o.merge_px + 1}));
  cv::Mat labels, stats, centroids;
  const int groups = cv::connectedComponentsWithStats(grouped, labels, stats, centroids, 8, CV_32S);
  const cv::Rect image(0, 0, bgr8.cols, bgr8.rows);
  for (int g = 1; g < groups; ++g) {
    const cv::Rect box(stats.at<int>(g, cv::CC_STAT_LEFT), stats.at<int>(g, cv::CC_STAT_TOP),
                       stats.at<int>(g, cv::CC_STAT_WIDTH), stats.at<int>(g, cv::CC_STAT_HEIGHT));
    // A window that comes out nearly all rock held too little ground for GrabCut's ground model
    // (a big rock, small seeds): once more with a window twice as wide, else the seeds alone.
    for (double scale : {1.0, 2.0}) {
      const int gx = static_cast<int>(std::lround(scale * std::max<double>(o.min_grow_px, o.grow * box.width)));
      const int gy = static_cast<int>(std::lround(scale * std::max<double>(o.min_grow_px, o.grow * box.height)));
      const cv::Rect window = cv::Rect(box.x - gx, box.y - gy, box.width + 2 * gx, box.height + 2 * gy) & image;
      // Every seed in the window is probable rock (a neighbouring group's rock is a rock too).
      cv::Mat mask(window.size(), CV_8U, cv::Scalar(cv::GC_PR_BGD));
      mask.setTo(cv::GC_PR_FGD, seeds(window));
      const int seed_px = cv::countNonZero(seeds(window));
      if (seed_px == 0 || seed_px == window.area()) break;  // nothing to learn one of the two models from
      cv::Mat background_model, foreground_model;
      cv::grabCut(bgr8(window), mask, cv::Rect(), background_model, foreground_model, o.iterations, cv::GC_INIT_WITH_MASK);
      const cv::Mat rock = (mask == cv::GC_FGD) | (mask == cv::GC_PR_FGD);
      if (cv::countNonZero(rock) > o.max_window_share * window.area()) continue;
      cv::Mat target = out(window);
      target |= rock;
      break;
    }
  }
  return out;
}

}  // namespace rovernav::roi
