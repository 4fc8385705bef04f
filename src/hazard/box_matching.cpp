// 001_e93c7ad28761889e.txt section 2.2.1: each segmented box searched in a band of the right image
// by normalised cross-correlation (cv::matchTemplate's TM_CCOEFF_NORMED is Eq. 2).
#include <opencv2/imgproc.hpp>

#include "hazard/detector_steps.h"

namespace rovernav::hazard::detail {

std::optional<BoxMatch> MatchBox(const cv::Mat& left, const cv::Mat& right, const cv::Rect& box,
                                 int max_disparity_px, const DetectorOptions::Matching& o, Workload& work) {
  // The right counterpart lies left of the box, within the disparity of min_depth_m.
  const cv::Rect image_rect(0, 0, right.cols, right.rows);
  const int x0 = box.x - max_disparity_px, x1 = box.br().x + o.band_margin_px;
  const int y0 = box.y - o.band_margin_px, y1 = box.br().y + o.band_margin_px;
  const cv::Rect band = cv::Rect(x0, y0, x1 - x0, y1 - y0) & image_rect;
  if (band.width < box.width || band.height < box.height) return std::nullopt;
  const cv::Mat templ = left(box);
  cv::Scalar mean, stddev;
  cv::meanStdDev(templ, mean, stddev);
  if (stddev[0] < 1.0) return std::nullopt;  // a flat template has no defined R(u, v)
  cv::Mat score;
  cv::matchTemplate(right(band), templ, score, cv::TM_CCOEFF_NORMED);  // Eq. 2
  work.template_match_area_px += band.area();
  work.template_match_ops += static_cast<std::int64_t>(score.total()) * box.area();
  double best_score = 0;
  cv::Point best;
  cv::minMaxLoc(score, nullptr, &best_score, nullptr, &best);
  if (!(best_score >= o.min_ncc)) return std::nullopt;
  ++work.boxes_matched;
  BoxMatch m;
  m.box = box;
  m.box_right = cv::Rect(band.x + best.x, band.y + best.y, box.width, box.height);
  m.ncc = best_score;
  return m;
}

}  // namespace rovernav::hazard::detail
