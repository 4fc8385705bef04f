#include "eval/rock_mask_score.h"

#include <map>
#include <opencv2/imgproc.hpp>

namespace rovernav::eval {

void RockMaskScore::Add(const RockMaskScore& o) {
  predicted_px += o.predicted_px;
  truth_px += o.truth_px;
  intersection_px += o.intersection_px;
  union_px += o.union_px;
  truth_rocks += o.truth_rocks;
  rocks_found += o.rocks_found;
  rocks_detected += o.rocks_detected;
  rock_rois += o.rock_rois;
  rock_rois_on_rock += o.rock_rois_on_rock;
  rois += o.rois;
  outline_px += o.outline_px;
  outline_intersection_px += o.outline_intersection_px;
  outline_union_px += o.outline_union_px;
  rocks_outlined += o.rocks_outlined;
  outlines += o.outlines;
  outlines_correct += o.outlines_correct;
}

void ScoreRockOutline(const cv::Mat& outline8, const cv::Mat& truth8, int min_rock_area_px, RockMaskScore* score) {
  CV_Assert(outline8.type() == CV_8U && truth8.type() == CV_8U && outline8.size() == truth8.size());
  const cv::Mat outline = outline8 != 0, truth = truth8 != 0;
  score->outline_px = cv::countNonZero(outline);
  score->outline_intersection_px = cv::countNonZero(outline & truth);
  score->outline_union_px = cv::countNonZero(outline | truth);
  // Instances: the overlap of every (outline component, rock) pair, then IoU >= 0.5.
  cv::Mat outline_labels, outline_stats, rock_labels, rock_stats, centroids;
  const int n_outlines = cv::connectedComponentsWithStats(outline, outline_labels, outline_stats, centroids, 8, CV_32S);
  const int n_rocks = cv::connectedComponentsWithStats(truth, rock_labels, rock_stats, centroids, 8, CV_32S);
  std::map<std::pair<int, int>, int> overlap_px;
  for (int y = 0; y < outline.rows; ++y)
    for (int x = 0; x < outline.cols; ++x) {
      const int a = outline_labels.at<int>(y, x), b = rock_labels.at<int>(y, x);
      if (a > 0 && b > 0) ++overlap_px[{a, b}];
    }
  std::vector<bool> outlined(static_cast<std::size_t>(n_rocks), false), correct(static_cast<std::size_t>(n_outlines), false);
  for (const auto& [pair, px] : overlap_px) {
    const auto [a, b] = pair;
    const int united = outline_stats.at<int>(a, cv::CC_STAT_AREA) + rock_stats.at<int>(b, cv::CC_STAT_AREA) - px;
    if (2 * px < united) continue;
    outlined[static_cast<std::size_t>(b)] = true;
    correct[static_cast<std::size_t>(a)] = true;
  }
  for (int b = 1; b < n_rocks; ++b)
    if (rock_stats.at<int>(b, cv::CC_STAT_AREA) >= min_rock_area_px) score->rocks_outlined += outlined[static_cast<std::size_t>(b)];
  for (int a = 1; a < n_outlines; ++a) {
    if (outline_stats.at<int>(a, cv::CC_STAT_AREA) < min_rock_area_px) continue;
    ++score->outlines;
    score->outlines_correct += correct[static_cast<std::size_t>(a)];
  }
}

RockMaskScore ScoreRockMask(const cv::Mat& roi_labels, const std::vector<bool>& roi_is_rock, const cv::Mat& truth8,
                            int min_rock_area_px) {
  CV_Assert(roi_labels.type() == CV_32S && truth8.type() == CV_8U && roi_labels.size() == truth8.size());
  cv::Mat rocks, stats, centroids;
  const int n_components = cv::connectedComponentsWithStats(truth8 != 0, rocks, stats, centroids, 8, CV_32S);
  const std::size_t n_rois = roi_is_rock.size();
  // Per ROI: its pixels, those on any mask rock, and those on each rock.
  std::vector<int> roi_px(n_rois, 0), roi_on_rock_px(n_rois, 0);
  std::vector<std::map<int, int>> roi_px_per_rock(n_rois);
  RockMaskScore s;
  s.rois = static_cast<int>(n_rois);
  for (int y = 0; y < truth8.rows; ++y)
    for (int x = 0; x < truth8.cols; ++x) {
      const int roi = roi_labels.at<int>(y, x);
      const int rock = rocks.at<int>(y, x);
      const bool is_truth = rock > 0;
      bool is_predicted = false;
      if (roi > 0) {
        const auto i = static_cast<std::size_t>(roi - 1);
        CV_Assert(i < n_rois);
        is_predicted = roi_is_rock[i];
        ++roi_px[i];
        if (is_truth) {
          ++roi_on_rock_px[i];
          ++roi_px_per_rock[i][rock];
        }
      }
      s.predicted_px += is_predicted;
      s.truth_px += is_truth;
      s.intersection_px += is_predicted && is_truth;
      s.union_px += is_predicted || is_truth;
    }
  std::vector<bool> found(static_cast<std::size_t>(n_components), false), detected(found);
  for (std::size_t i = 0; i < n_rois; ++i) {
    if (roi_px[i] == 0) continue;
    if (roi_is_rock[i]) {
      ++s.rock_rois;
      s.rock_rois_on_rock += 2 * roi_on_rock_px[i] >= roi_px[i];
    }
    for (const auto& [rock, px] : roi_px_per_rock[i])
      if (2 * px >= roi_px[i]) {
        detected[static_cast<std::size_t>(rock)] = true;
        if (roi_is_rock[i]) found[static_cast<std::size_t>(rock)] = true;
      }
  }
  for (int c = 1; c < n_components; ++c) {
    if (stats.at<int>(c, cv::CC_STAT_AREA) < min_rock_area_px) continue;
    ++s.truth_rocks;
    s.rocks_found += found[static_cast<std::size_t>(c)];
    s.rocks_detected += detected[static_cast<std::size_t>(c)];
  }
  return s;
}

cv::Mat RockPixelsOfMask(const cv::Mat& mask_bgr8) {
  cv::Mat bgr = mask_bgr8;
  if (bgr.channels() == 1) cv::cvtColor(mask_bgr8, bgr, cv::COLOR_GRAY2BGR);
  cv::Mat rock;
  cv::inRange(bgr, cv::Scalar(0, 128, 128), cv::Scalar(127, 255, 255), rock);
  return rock;
}

}  // namespace rovernav::eval
