// 001_e93c7ad28761889e.txt section 2.2.2, the paper's point back-end: FAST corners inside both
// matched boxes, SIFT descriptors, a brute-force matcher with Lowe's ratio test, triangulation.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "hazard/detector_steps.h"

namespace rovernav::hazard::detail {
namespace {

// FAST corners of image(roi), the strongest max_corners_per_box, in full-image coordinates.
std::vector<cv::KeyPoint> FastCorners(const cv::Mat& grey, const cv::Rect& roi, const DetectorOptions::Corners& o) {
  std::vector<cv::KeyPoint> corners;
  cv::FAST(grey(roi), corners, o.fast_threshold, true);
  cv::KeyPointsFilter::retainBest(corners, o.max_corners_per_box);
  for (cv::KeyPoint& k : corners) {
    k.pt += cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
    k.size = static_cast<float>(o.descriptor_size_px);
    k.angle = 0;  // stereo pairs are (nearly) upright: no orientation assignment
    k.octave = 0;
  }
  return corners;
}

// Refines the right-image match of left pixel `left_px` near `right_px` by the NCC of a 9x9 patch
// over +-2 px and a parabola through the peak's neighbours (not in the paper). Unchanged when near
// the border.
cv::Point2f RefineSubpixel(const cv::Mat& left, const cv::Mat& right, cv::Point2f left_px, cv::Point2f right_px) {
  constexpr int kHalf = 4, kSearch = 2;
  const cv::Point l(cvRound(left_px.x), cvRound(left_px.y));
  const cv::Point r(cvRound(right_px.x), cvRound(right_px.y));
  const cv::Rect patch(l.x - kHalf, l.y - kHalf, 2 * kHalf + 1, 2 * kHalf + 1);
  const cv::Rect region(r.x - kHalf - kSearch, r.y - kHalf - kSearch, 2 * (kHalf + kSearch) + 1,
                        2 * (kHalf + kSearch) + 1);
  if ((patch & cv::Rect(0, 0, left.cols, left.rows)) != patch ||
      (region & cv::Rect(0, 0, right.cols, right.rows)) != region) {
    return right_px;
  }
  cv::Mat score;
  cv::matchTemplate(right(region), left(patch), score, cv::TM_CCOEFF_NORMED);
  cv::Point best;
  cv::minMaxLoc(score, nullptr, nullptr, nullptr, &best);
  auto offset = [&](int x, int y, int dx, int dy) {
    if (x - dx < 0 || y - dy < 0 || x + dx >= score.cols || y + dy >= score.rows) return 0.0;
    const double a = score.at<float>(y - dy, x - dx), b = score.at<float>(y, x), c = score.at<float>(y + dy, x + dx);
    const double denominator = a - 2 * b + c;
    return std::abs(denominator) < 1e-9 ? 0.0 : std::clamp(0.5 * (a - c) / denominator, -0.5, 0.5);
  };
  const double x = best.x + offset(best.x, best.y, 1, 0);
  const double y = best.y + offset(best.x, best.y, 0, 1);
  // The patch centre sits kHalf into the window; the window starts at l - (r - kSearch) offsets.
  return cv::Point2f(static_cast<float>(region.x + kHalf + x + (left_px.x - l.x)),
                     static_cast<float>(region.y + kHalf + y + (left_px.y - l.y)));
}

}  // namespace

bool FindCorners(const cv::Mat& left, const cv::Mat& right, const DetectorOptions::Corners& o, BoxMatch& m,
                 Workload& work) {
  m.corners_left = FastCorners(left, m.box, o);
  m.corners_right = FastCorners(right, m.box_right, o);
  work.fast_corners += static_cast<int>(m.corners_left.size() + m.corners_right.size());
  return m.corners_left.size() >= 2 && m.corners_right.size() >= 2;
}

void DescribeCorners(cv::Feature2D& sift, const cv::Mat& image, std::vector<BoxMatch>& matches, bool left_side) {
  std::vector<cv::KeyPoint> all;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    for (cv::KeyPoint k : left_side ? matches[i].corners_left : matches[i].corners_right) {
      k.class_id = static_cast<int>(i);
      all.push_back(k);
    }
  }
  if (all.empty()) return;
  cv::Mat descriptors;
  sift.compute(image, all, descriptors);
  // Back to the boxes: descriptor row r belongs to the box of all[r] (its class_id).
  std::vector<std::vector<int>> rows(matches.size());
  for (std::size_t r = 0; r < all.size(); ++r) rows[all[r].class_id].push_back(static_cast<int>(r));
  for (std::size_t i = 0; i < matches.size(); ++i) {
    std::vector<cv::KeyPoint>& corners = left_side ? matches[i].corners_left : matches[i].corners_right;
    cv::Mat& out = left_side ? matches[i].descriptors_left : matches[i].descriptors_right;
    corners.clear();
    out.create(static_cast<int>(rows[i].size()), descriptors.cols, descriptors.type());
    for (std::size_t j = 0; j < rows[i].size(); ++j) {
      corners.push_back(all[rows[i][j]]);
      descriptors.row(rows[i][j]).copyTo(out.row(static_cast<int>(j)));
    }
  }
}

std::vector<StereoPoint> TriangulateCorners(const StereoRig& rig, const cv::DescriptorMatcher& matcher,
                                            const cv::Mat& left, const cv::Mat& right, const BoxMatch& m,
                                            const DetectorOptions::Corners& o, Workload& work) {
  work.descriptors += m.descriptors_left.rows + m.descriptors_right.rows;
  std::vector<StereoPoint> points;
  if (m.descriptors_left.rows < 1 || m.descriptors_right.rows < 2) return points;
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(m.descriptors_left, m.descriptors_right, knn, 2);
  work.pairs_compared += static_cast<std::int64_t>(m.descriptors_left.rows) * m.descriptors_right.rows;
  for (const auto& pair : knn) {
    if (pair.size() < 2 || !(pair[0].distance < o.ratio * pair[1].distance)) continue;
    ++work.matches;
    const cv::Point2f pl = m.corners_left[pair[0].queryIdx].pt;
    cv::Point2f pr = m.corners_right[pair[0].trainIdx].pt;
    if (o.subpixel_refine) pr = RefineSubpixel(left, right, pl, pr);
    const auto point = Triangulate(rig, Eigen::Vector2d(pl.x, pl.y), Eigen::Vector2d(pr.x, pr.y));
    if (!point || point->reprojection_error_px > o.max_reprojection_px) continue;
    points.push_back({point->p_left, pl.y});
  }
  work.points_triangulated += static_cast<int>(points.size());
  return points;
}

}  // namespace rovernav::hazard::detail
