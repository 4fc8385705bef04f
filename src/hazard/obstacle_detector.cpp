#include "hazard/obstacle_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/robust_stats.h"
#include "core/union_find.h"
#include "geometry/rectified_stereo.h"

namespace rovernav::hazard {
namespace {

cv::Mat Grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

// FAST corners of image(roi), the strongest `max_corners`, in full-image coordinates.
std::vector<cv::KeyPoint> FastCorners(const cv::Mat& grey, const cv::Rect& roi, const DetectorOptions& o) {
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
// over +-2 px and a parabola through the peak's neighbours. Unchanged when near the border.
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

double Clamp01(double value) { return std::clamp(value, 0.0, 1.0); }


}  // namespace

std::string DetectorOptions::Validate() const {
  if (const std::string e = segmentation.Validate(); !e.empty()) return "segmentation: " + e;
  if (!(min_depth_m > 0)) return "min_depth_m must be > 0";
  if (band_margin_px < 0) return "band_margin_px must be >= 0";
  if (!(min_ncc >= -1 && min_ncc <= 1)) return "min_ncc must be in [-1, 1]";
  if (fast_threshold < 1 || fast_threshold > 255) return "fast_threshold must be in [1, 255]";
  if (max_corners_per_box < 1) return "max_corners_per_box must be >= 1";
  if (!(descriptor_size_px > 0)) return "descriptor_size_px must be > 0";
  if (!(ratio > 0 && ratio <= 1)) return "ratio must be in (0, 1]";
  if (!(max_reprojection_px > 0)) return "max_reprojection_px must be > 0";
  if (!(outlier_sigmas > 0)) return "outlier_sigmas must be > 0";
  if (min_points < 2) return "min_points must be >= 2";
  if (!(full_confidence_depth_m >= 0 && zero_confidence_depth_m > full_confidence_depth_m))
    return "need 0 <= full_confidence_depth_m < zero_confidence_depth_m";
  if (!(max_depth_std_m > 0)) return "max_depth_std_m must be > 0";
  if (!(ground_radius_m > 0)) return "ground_radius_m must be > 0";
  if (!(ground_percentile >= 0 && ground_percentile <= 1)) return "ground_percentile must be in [0, 1]";
  if (ground_min_points < 1) return "ground_min_points must be >= 1";
  if (!(min_elevation_m >= 0)) return "min_elevation_m must be >= 0";
  if (!(cluster_link_m > 0)) return "cluster_link_m must be > 0";
  if (!(cluster_link_per_m2 >= 0)) return "cluster_link_per_m2 must be >= 0";
  if (!(cluster_link_across_px >= 0)) return "cluster_link_across_px must be >= 0";
  if (!(same_box_link_m >= 0)) return "same_box_link_m must be >= 0";
  if (min_cluster_points < min_points) return "min_cluster_points must be >= min_points";
  if (!(dense_min_depth_m > 0)) return "dense_min_depth_m must be > 0";
  if (!(dense_max_depth_m > dense_min_depth_m)) return "dense_max_depth_m must be > dense_min_depth_m";
  if (dense_block_px < 5 || dense_block_px > 51 || dense_block_px % 2 == 0)
    return "dense_block_px must be odd and in [5, 51]";
  if (dense_uniqueness_percent < 0 || dense_uniqueness_percent > 100) return "dense_uniqueness_percent in [0, 100]";
  if (dense_texture_threshold < 0) return "dense_texture_threshold must be >= 0";
  if (dense_stride_px < 1) return "dense_stride_px must be >= 1";
  if (dense_max_points_per_box < 1) return "dense_max_points_per_box must be >= 1";
  if (dense_min_points < 2) return "dense_min_points must be >= 2";
  if (!(dense_min_points_range_m >= 0)) return "dense_min_points_range_m must be >= 0";
  if (dense_min_points_far < 2 || dense_min_points_far > dense_min_points)
    return "dense_min_points_far must be in [2, dense_min_points]";
  if (!(dense_cell_m > 0)) return "dense_cell_m must be > 0";
  if (!(elevation_noise_px >= 0) || !(elevation_sigmas >= 0)) {
    return "elevation_noise_px and elevation_sigmas must be >= 0";
  }
  if (!(height_quantile > 0.5 && height_quantile <= 1)) return "height_quantile must be in (0.5, 1]";
  return {};
}

double HarmonicConfidence(double c_md, double c_std, double c_v) {
  if (!(c_md > 0 && c_std > 0 && c_v > 0)) return 0;
  return 3.0 / (1.0 / c_md + 1.0 / c_std + 1.0 / c_v);  // Eq. 5
}

double ElevationThresholdM(const DetectorOptions& options, double range_m, double camera_height_m,
                           double focal_times_baseline_px_m) {
  const double vertical_error_m =
      range_m * std::max(0.0, camera_height_m) * options.elevation_noise_px / focal_times_baseline_px_m;
  return std::max(options.min_elevation_m, options.elevation_sigmas * vertical_error_m);
}

double RectifiedGroundPlane::DisparityPx(double u, double v) const {
  const Eigen::Vector3d ray = R_body_rect * Eigen::Vector3d((u - cx_left) / fx, (v - cy) / fy, 1);
  if (!(ray.z() < 0) || !(camera_height_m > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double depth_m = camera_height_m / -ray.z();  // rectified z of the ground point
  return fx * baseline_m / depth_m + (cx_left - cx_right);
}

bool RectifiedGroundPlane::SeenByRight(double u, double v) const {
  const double d = DisparityPx(u, v);
  return std::isnan(d) || u - d >= 0;
}

struct ObstacleDetector::Impl {
  StereoRig rig;
  DetectorOptions options;
  Rigid3d T_body_left;
  int max_disparity_px = 0;
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  cv::BFMatcher matcher{cv::NORM_L2};
  // Dense path: rectification (identity maps skipped when the rig is rectified already), the
  // rectified projection (p_rect = R_rect_left p_left; u = fx X/Z + cx_left, disparity
  // u_left - u_right = fx B / Z + cx_left - cx_right) and the block matcher.
  bool remap = false;
  cv::Mat map_left_1, map_left_2, map_right_1, map_right_2;
  Eigen::Matrix3d R_left_rect = Eigen::Matrix3d::Identity();
  double rect_fx = 0, rect_fy = 0, rect_cx_left = 0, rect_cx_right = 0, rect_cy = 0, rect_baseline_m = 0;
  // The rover's ground plane in the rectified frame: the left-border visibility check and the
  // camera height of ElevationThresholdM.
  RectifiedGroundPlane ground_plane;
  int dense_disparities = 0;  // multiple of 16
  cv::Ptr<cv::StereoBM> block_matcher;
  void SetUpDense();
  int MinPoints(bool cluster) const {
    if (options.dense_disparity) return options.dense_min_points;
    return cluster ? options.min_cluster_points : options.min_points;
  }

  // One segmented box through 2.2.1 and the FAST step of 2.2.2.
  struct BoxMatch {
    cv::Rect box, box_right;
    double ncc = 0;
    std::vector<cv::KeyPoint> corners_left, corners_right;
    cv::Mat descriptors_left, descriptors_right;
  };
  bool MatchBox(const cv::Mat& left, const cv::Mat& right, const cv::Rect& box, Workload& work, BoxMatch* m) const;
  void DescribeAll(const cv::Mat& image, std::vector<BoxMatch>& matches, bool left_side) const;
  struct Point {
    Eigen::Vector3d p_left;
    double v_px;
    Eigen::Vector3d p_site = Eigen::Vector3d::Zero();
    int box = -1;  // index into the frame's BoxMatch list (-1: outside every box, dense whole image)
    int u_px = 0, disparity_px = 0;  // dense path
  };
  std::vector<Point> TriangulateBox(const cv::Mat& left, const cv::Mat& right, const BoxMatch& m,
                                    Workload& work) const;
  // Eq. 3 removal over `points`, then the candidate of the survivors. ground_z: NaN for the paper's
  // Eq. 4 (max Zw - min Zw), else the height is max Zw - ground_z. False when fewer than
  // min_points survive (MinPoints, or DenseClusterMinPoints for a dense cluster).
  bool Candidate(const std::vector<Point>& points, const BoxMatch& m, double ground_z, bool cluster,
                 int min_points, ObstacleCandidate* c) const;
  // The fewest points a dense cluster needs; points_in_boxes of them lie in segmented boxes.
  int DenseClusterMinPoints(const std::vector<Point>& cluster, int points_in_boxes) const;
  void GroundRelativeClusters(const std::vector<BoxMatch>& matches, std::vector<Point>& points,
                              FrameDetections& out) const;
  // Dense path: block-matched points of every matched box (site frame filled by the caller), and
  // the ground-relative clusters on cells.
  std::vector<Point> DensePoints(const cv::Mat& left, const cv::Mat& right, const cv::Mat& depth_left_m,
                                 const std::vector<BoxMatch>& matches,
                                 Workload& work) const;
  // camera_xy: the left camera's site-frame (x, y), the origin of the rays along which depth errs.
  void DenseClusters(const std::vector<BoxMatch>& matches, const std::vector<Point>& points,
                     const Eigen::Vector2d& camera_xy, FrameDetections& out) const;
};

ObstacleDetector::ObstacleDetector(const StereoRig& rig, const DetectorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (const std::string e = rig.Validate(); !e.empty()) throw InputError("obstacle detector rig: " + e);
  if (const std::string e = options.Validate(); !e.empty()) throw InputError("obstacle detector options: " + e);
  impl_->rig = rig;
  impl_->options = options;
  impl_->T_body_left = rig.T_body_left;
  impl_->max_disparity_px =
      static_cast<int>(std::ceil(rig.left.fx * rig.BaselineM() / options.min_depth_m)) + options.band_margin_px;
  if (options.dense_disparity) impl_->SetUpDense();
}

void ObstacleDetector::Impl::SetUpDense() {
  if (IsRectified(rig)) {
    remap = false;
    R_left_rect.setIdentity();
    rect_fx = rig.left.fx;
    rect_fy = rig.left.fy;
    rect_cx_left = rig.left.cx;
    rect_cx_right = rig.right.cx;
    rect_cy = rig.left.cy;
    rect_baseline_m = rig.BaselineM();
  } else {
    // cv::stereoRectify on the calibration; the boxes (left-image pixels) are used as they are on
    // the rectified left image, which is close for a well-aligned rig.
    auto to_cv = [](const PinholeIntrinsics& in, cv::Mat* K, cv::Mat* D) {
      *K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
      *D = (cv::Mat_<double>(1, 5) << in.distortion[0], in.distortion[1], in.distortion[2], in.distortion[3],
            in.distortion[4]);
    };
    cv::Mat K1, D1, K2, D2, R, T, R1, R2, P1, P2, Q;
    to_cv(rig.left, &K1, &D1);
    to_cv(rig.right, &K2, &D2);
    const Eigen::Matrix3d rotation = rig.T_right_left.rotation();
    const Eigen::Vector3d translation = rig.T_right_left.translation();
    R = (cv::Mat_<double>(3, 3) << rotation(0, 0), rotation(0, 1), rotation(0, 2), rotation(1, 0), rotation(1, 1),
         rotation(1, 2), rotation(2, 0), rotation(2, 1), rotation(2, 2));
    T = (cv::Mat_<double>(3, 1) << translation.x(), translation.y(), translation.z());
    const cv::Size size(rig.left.width, rig.left.height);
    cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0, size);
    if (!(P2.at<double>(0, 3) < 0)) {
      throw InputError("obstacle detector rig: the right camera is not to the right of the left one after "
                       "rectification (dense disparity needs a horizontal rig; use the sparse path)");
    }
    cv::initUndistortRectifyMap(K1, D1, R1, P1, size, CV_16SC2, map_left_1, map_left_2);
    cv::initUndistortRectifyMap(K2, D2, R2, P2, size, CV_16SC2, map_right_1, map_right_2);
    remap = true;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R_left_rect(r, c) = R1.at<double>(c, r);  // transpose: rect -> left
    }
    rect_fx = P1.at<double>(0, 0);
    rect_fy = P1.at<double>(1, 1);
    rect_cx_left = P1.at<double>(0, 2);
    rect_cx_right = P2.at<double>(0, 2);
    rect_cy = P1.at<double>(1, 2);
    rect_baseline_m = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  }
  ground_plane = {T_body_left.rotation() * R_left_rect, T_body_left.translation().z(), rect_fx, rect_fy,
                  rect_cx_left, rect_cx_right, rect_cy, rect_baseline_m};
  const double max_disparity = rect_fx * rect_baseline_m / options.dense_min_depth_m + (rect_cx_left - rect_cx_right);
  dense_disparities = std::max(16, static_cast<int>(std::ceil(max_disparity / 16.0)) * 16);
  block_matcher = cv::StereoBM::create(dense_disparities, options.dense_block_px);
  block_matcher->setUniquenessRatio(options.dense_uniqueness_percent);
  block_matcher->setTextureThreshold(options.dense_texture_threshold);
  block_matcher->setSpeckleWindowSize(40);  // disparity blobs smaller than this (px) are mismatches
  block_matcher->setSpeckleRange(32);       // ... within 2 px of each other (fixed point x16)
}

ObstacleDetector::~ObstacleDetector() = default;
ObstacleDetector::ObstacleDetector(ObstacleDetector&&) noexcept = default;
ObstacleDetector& ObstacleDetector::operator=(ObstacleDetector&&) noexcept = default;
const StereoRig& ObstacleDetector::rig() const { return impl_->rig; }
const DetectorOptions& ObstacleDetector::options() const { return impl_->options; }
bool ObstacleDetector::AcceptsDepthMaps() const { return impl_->options.dense_disparity && !impl_->remap; }

FrameDetections ObstacleDetector::Detect(const cv::Mat& left, const cv::Mat& right, const Rigid3d& T_site_body,
                                         const cv::Mat& depth_left_m) const {
  const StereoRig& rig = impl_->rig;
  for (const cv::Mat* image : {&left, &right}) {
    if (image->empty() || image->depth() != CV_8U || (image->channels() != 1 && image->channels() != 3) ||
        image->cols != rig.left.width || image->rows != rig.left.height) {
      throw InputError("obstacle detector expects 8-bit 1- or 3-channel images of " +
                       std::to_string(rig.left.width) + "x" + std::to_string(rig.left.height));
    }
  }
  if (!depth_left_m.empty()) {
    if (!AcceptsDepthMaps()) {
      throw InputError("obstacle detector: a given depth map needs the dense path on a rectified rig");
    }
    if (depth_left_m.type() != CV_32F || depth_left_m.size() != left.size()) {
      throw InputError("obstacle detector: the depth map must be float32 of " + std::to_string(rig.left.width) + "x" +
                       std::to_string(rig.left.height));
    }
  }
  FrameDetections out;
  const SegmentationResult segmentation = Segment(left, impl_->options.segmentation);  // 2.1
  out.workload.pixels_filtered = segmentation.pixels_filtered;
  out.workload.boxes = static_cast<int>(segmentation.boxes.size());
  const cv::Mat left_grey = Grey(left), right_grey = Grey(right);
  const Rigid3d T_site_left = T_site_body * impl_->T_body_left;
  std::vector<Impl::BoxMatch> matches;
  for (const cv::Rect& box : segmentation.boxes) {
    Impl::BoxMatch m;
    if (impl_->MatchBox(left_grey, right_grey, box, out.workload, &m)) matches.push_back(std::move(m));
  }
  if (impl_->options.dense_disparity) {
    std::vector<Impl::Point> points = impl_->DensePoints(left_grey, right_grey, depth_left_m, matches, out.workload);
    for (Impl::Point& p : points) p.p_site = T_site_left * p.p_left;
    if (impl_->options.ground_relative_clusters) {
      impl_->DenseClusters(matches, points, T_site_left.translation().head<2>(), out);
    } else {
      std::vector<std::vector<Impl::Point>> of_box(matches.size());
      for (const Impl::Point& p : points) of_box[p.box].push_back(p);
      for (std::size_t i = 0; i < matches.size(); ++i) {
        ObstacleCandidate c;  // the paper's 2.2.3 on the dense points: one candidate per box
        if (impl_->Candidate(of_box[i], matches[i], std::numeric_limits<double>::quiet_NaN(), false,
                             impl_->MinPoints(false), &c)) {
          out.candidates.push_back(c);
        }
      }
    }
    return out;
  }
  // SIFT descriptors of all boxes' corners at once per image (one Gaussian pyramid each).
  impl_->DescribeAll(left_grey, matches, true);
  impl_->DescribeAll(right_grey, matches, false);
  std::vector<Impl::Point> all_points;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    std::vector<Impl::Point> points = impl_->TriangulateBox(left_grey, right_grey, matches[i], out.workload);
    for (Impl::Point& p : points) {
      p.p_site = T_site_left * p.p_left;
      p.box = static_cast<int>(i);
    }
    if (!impl_->options.ground_relative_clusters) {
      ObstacleCandidate c;  // the paper's 2.2.3: one candidate per box
      if (impl_->Candidate(points, matches[i], std::numeric_limits<double>::quiet_NaN(), false,
                             impl_->MinPoints(false), &c)) {
        out.candidates.push_back(c);
      }
    } else {
      all_points.insert(all_points.end(), points.begin(), points.end());
    }
  }
  if (impl_->options.ground_relative_clusters) impl_->GroundRelativeClusters(matches, all_points, out);
  return out;
}

void ObstacleDetector::Impl::DescribeAll(const cv::Mat& image, std::vector<BoxMatch>& matches, bool left_side) const {
  std::vector<cv::KeyPoint> all;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    for (cv::KeyPoint k : left_side ? matches[i].corners_left : matches[i].corners_right) {
      k.class_id = static_cast<int>(i);
      all.push_back(k);
    }
  }
  if (all.empty()) return;
  cv::Mat descriptors;
  sift->compute(image, all, descriptors);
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

bool ObstacleDetector::Impl::MatchBox(const cv::Mat& left, const cv::Mat& right, const cv::Rect& box, Workload& work,
                                      BoxMatch* m) const {
  const DetectorOptions& o = options;
  // 2.2.1: the right counterpart lies left of the box, within the disparity of min_depth_m.
  const cv::Rect image_rect(0, 0, right.cols, right.rows);
  const int x0 = box.x - max_disparity_px, x1 = box.br().x + o.band_margin_px;
  const int y0 = box.y - o.band_margin_px, y1 = box.br().y + o.band_margin_px;
  const cv::Rect band = cv::Rect(x0, y0, x1 - x0, y1 - y0) & image_rect;
  if (band.width < box.width || band.height < box.height) return false;
  const cv::Mat templ = left(box);
  cv::Scalar mean, stddev;
  cv::meanStdDev(templ, mean, stddev);
  if (stddev[0] < 1.0) return false;  // a flat template has no defined R(u, v)
  cv::Mat score;
  cv::matchTemplate(right(band), templ, score, cv::TM_CCOEFF_NORMED);  // Eq. 2
  work.template_match_area_px += band.area();
  work.template_match_ops += static_cast<std::int64_t>(score.total()) * box.area();
  double best_score = 0;
  cv::Point best;
  cv::minMaxLoc(score, nullptr, &best_score, nullptr, &best);
  if (!(best_score >= o.min_ncc)) return false;
  ++work.boxes_matched;
  const cv::Rect box_right(band.x + best.x, band.y + best.y, box.width, box.height);

  // 2.2.2: FAST corners in both boxes, SIFT descriptors, brute force with Lowe's ratio test.
  m->box = box;
  m->box_right = box_right;
  m->ncc = best_score;
  if (o.dense_disparity) return true;  // the box's points come from the dense disparity
  m->corners_left = FastCorners(left, box, o);
  m->corners_right = FastCorners(right, box_right, o);
  work.fast_corners += static_cast<int>(m->corners_left.size() + m->corners_right.size());
  return m->corners_left.size() >= 2 && m->corners_right.size() >= 2;
}

std::vector<ObstacleDetector::Impl::Point> ObstacleDetector::Impl::TriangulateBox(const cv::Mat& left,
                                                                                 const cv::Mat& right,
                                                                                 const BoxMatch& m,
                                                                                 Workload& work) const {
  const DetectorOptions& o = options;
  const std::vector<cv::KeyPoint>& corners_left = m.corners_left;
  const std::vector<cv::KeyPoint>& corners_right = m.corners_right;
  const cv::Mat& descriptors_left = m.descriptors_left;
  const cv::Mat& descriptors_right = m.descriptors_right;
  work.descriptors += descriptors_left.rows + descriptors_right.rows;
  std::vector<Point> points;
  if (descriptors_left.rows < 1 || descriptors_right.rows < 2) return points;
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(descriptors_left, descriptors_right, knn, 2);
  work.pairs_compared += static_cast<std::int64_t>(descriptors_left.rows) * descriptors_right.rows;
  for (const auto& pair : knn) {
    if (pair.size() < 2 || !(pair[0].distance < o.ratio * pair[1].distance)) continue;
    ++work.matches;
    const cv::Point2f pl = corners_left[pair[0].queryIdx].pt;
    cv::Point2f pr = corners_right[pair[0].trainIdx].pt;
    if (o.subpixel_refine) pr = RefineSubpixel(left, right, pl, pr);
    const auto point = Triangulate(rig, Eigen::Vector2d(pl.x, pl.y), Eigen::Vector2d(pr.x, pr.y));
    if (!point || point->reprojection_error_px > o.max_reprojection_px) continue;
    points.push_back({point->p_left, pl.y});
  }
  work.points_triangulated += static_cast<int>(points.size());
  return points;
}

int ObstacleDetector::Impl::DenseClusterMinPoints(const std::vector<Point>& cluster, int points_in_boxes) const {
  const DetectorOptions& o = options;
  const int full = o.dense_min_points;
  const int n = static_cast<int>(cluster.size());
  if (!(o.dense_min_points_range_m > 0) || n >= full || n < o.dense_min_points_far) return full;
  // A rock's pixel count falls as 1 / range^2, so a fixed minimum drops small rocks at the
  // triangle's far edge (a 17 cm rock at 9 m keeps about 12 points above the grown elevation
  // threshold). Only clusters the segmentation (001 section 2.1) also saw get the lower minimum:
  // an image cue independent of the disparity, which stereo speckle outside the boxes lacks.
  if (2 * points_in_boxes < n) return full;
  std::vector<double> ranges_m;
  for (const Point& p : cluster) ranges_m.push_back(p.p_left.norm());
  const double range_m = QuantileInPlace(ranges_m, 0.5);
  if (range_m <= o.dense_min_points_range_m) return full;
  const double shrink = (o.dense_min_points_range_m / range_m) * (o.dense_min_points_range_m / range_m);
  return std::max(o.dense_min_points_far, static_cast<int>(std::lround(full * shrink)));
}

bool ObstacleDetector::Impl::Candidate(const std::vector<Point>& points, const BoxMatch& m, double ground_z,
                                       bool cluster, int min_points, ObstacleCandidate* out) const {
  const DetectorOptions& o = options;
  if (static_cast<int>(points.size()) < min_points) return false;
  // 2.2.3: depth D (Eq. 3) of every point, n-sigma removal.
  auto mean_std = [](const std::vector<double>& values) {
    double sum = 0, sum_sq = 0;
    for (double v : values) sum += v;
    const double m = sum / values.size();
    for (double v : values) sum_sq += (v - m) * (v - m);
    return std::pair(m, std::sqrt(sum_sq / values.size()));
  };
  std::vector<double> depths;
  for (const Point& p : points) depths.push_back(p.p_left.norm());
  const auto [depth_mean, depth_sigma] = mean_std(depths);
  std::vector<const Point*> inliers;
  std::vector<double> inlier_depths;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::abs(depths[i] - depth_mean) <= o.outlier_sigmas * depth_sigma) {
      inliers.push_back(&points[i]);
      inlier_depths.push_back(depths[i]);
    }
  }
  if (static_cast<int>(inliers.size()) < min_points) return false;

  ObstacleCandidate c;
  c.box_left = m.box;
  c.box_right = m.box_right;
  c.ncc = m.ncc;
  c.n_points = static_cast<int>(inliers.size());
  double z_min = 1e300, z_max = -1e300, v_min = 1e300, v_max = -1e300;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Point* p : inliers) {
    sum += p->p_site;
    z_min = std::min(z_min, p->p_site.z());
    z_max = std::max(z_max, p->p_site.z());
    v_min = std::min(v_min, p->v_px);
    v_max = std::max(v_max, p->v_px);
  }
  c.position_site = sum / static_cast<double>(inliers.size());
  for (const Point* p : inliers) {
    c.radius_m = std::max(c.radius_m, (p->p_site - c.position_site).head<2>().norm());
  }
  if (o.dense_disparity && o.height_quantile < 1) {
    // Dense points: max / min Zw as quantiles, so that a few mismatched pixels set no height.
    std::vector<double> zs;
    for (const Point* p : inliers) zs.push_back(p->p_site.z());
    z_max = QuantileInPlace(zs, o.height_quantile);
    z_min = QuantileInPlace(zs, 1 - o.height_quantile);
  }
  // Eq. 4; with ground-relative clusters the lowest point is the local ground under the cluster.
  c.height_m = std::isnan(ground_z) ? z_max - z_min : std::max(0.0, z_max - ground_z);
  std::vector<double> sorted = inlier_depths;
  c.median_depth_m = MedianInPlace(sorted);
  c.depth_std_m = mean_std(inlier_depths).second;
  // Confidences of 2.2.3 (the paper names them but gives no formula; linear ramps here).
  c.c_md = Clamp01((o.zero_confidence_depth_m - c.median_depth_m) /
                   (o.zero_confidence_depth_m - o.full_confidence_depth_m));
  c.c_std = Clamp01(1.0 - c.depth_std_m / o.max_depth_std_m);
  if (cluster) {
    // Vertical coverage of a cluster: its rows against the rows an object of its height spans at
    // its depth (fy h / d), since the cluster is a part of its box.
    const double expected_rows = rig.left.fy * c.height_m / std::max(c.median_depth_m, 1e-6);
    c.c_v = expected_rows <= 1 ? 1.0 : Clamp01((v_max - v_min + 1) / expected_rows);
  } else {
    c.c_v = Clamp01((v_max - v_min) / std::max(1, m.box.height - 1));
  }
  c.c_h = HarmonicConfidence(c.c_md, c.c_std, c.c_v);
  *out = c;
  return true;
}

void ObstacleDetector::Impl::GroundRelativeClusters(const std::vector<BoxMatch>& matches, std::vector<Point>& points,
                                                    FrameDetections& out) const {
  const DetectorOptions& o = options;
  const int n = static_cast<int>(points.size());
  if (n == 0) return;
  // The frame's robust ground plane z = a x + b y + c: least squares, then refits on the points
  // not more than 3 cm above it (drops the obstacles), 4 times.
  Eigen::Vector3d plane(0, 0, 0);
  {
    std::vector<char> use(n, 1);
    double z_lowest = 1e300;
    for (const Point& p : points) z_lowest = std::min(z_lowest, p.p_site.z());
    plane = Eigen::Vector3d(0, 0, z_lowest);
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
  }
  // Local ground under every point: the ground_percentile of the z of the points within
  // ground_radius_m (widened by the depth error like the links below).
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return points[a].p_site.x() < points[b].p_site.x(); });
  auto link_m = [&](int i) {
    const double d = points[i].p_left.norm();
    return o.cluster_link_m + o.cluster_link_per_m2 * d * d;
  };
  std::vector<double> ground(n), zs;
  std::vector<int> rank(n);
  for (int r = 0; r < n; ++r) rank[order[r]] = r;
  for (int i = 0; i < n; ++i) {
    const double radius = o.ground_radius_m + link_m(i) - o.cluster_link_m;
    const Eigen::Vector2d xy = points[i].p_site.head<2>();
    zs.clear();
    for (int r = rank[i]; r >= 0 && points[order[r]].p_site.x() >= xy.x() - radius; --r) {
      if ((points[order[r]].p_site.head<2>() - xy).norm() <= radius) zs.push_back(points[order[r]].p_site.z());
    }
    for (int r = rank[i] + 1; r < n && points[order[r]].p_site.x() <= xy.x() + radius; ++r) {
      if ((points[order[r]].p_site.head<2>() - xy).norm() <= radius) zs.push_back(points[order[r]].p_site.z());
    }
    const Eigen::Vector3d& q = points[i].p_site;
    const double plane_z = plane.x() * q.x() + plane.y() * q.y() + plane.z();
    if (static_cast<int>(zs.size()) < o.ground_min_points) {
      ground[i] = plane_z;
    } else {
      ground[i] = QuantileInPlace(zs, o.ground_percentile, QuantileRank::kFloor);
    }
  }
  // Obstacle points: single-linkage clusters over horizontal distance (union-find).
  UnionFind sets(n);
  std::vector<char> elevated(n);
  for (int i = 0; i < n; ++i) elevated[i] = points[i].p_site.z() - ground[i] > o.min_elevation_m;
  const double max_link = [&] {
    double m = 0;
    for (int i = 0; i < n; ++i) m = std::max(m, link_m(i));
    return std::max(m, o.same_box_link_m);
  }();
  for (int r = 0; r < n; ++r) {
    const int i = order[r];
    if (!elevated[i]) continue;
    for (int s = r + 1; s < n && points[order[s]].p_site.x() - points[i].p_site.x() <= max_link; ++s) {
      const int j = order[s];
      if (!elevated[j]) continue;
      double limit = std::max(link_m(i), link_m(j));
      if (points[i].box == points[j].box) limit = std::max(limit, o.same_box_link_m);
      if ((points[i].p_site.head<2>() - points[j].p_site.head<2>()).norm() <= limit) sets.Union(i, j);
    }
  }
  std::vector<std::vector<int>> clusters(n);
  for (int i = 0; i < n; ++i) {
    if (elevated[i]) clusters[sets.Find(i)].push_back(i);
  }
  // Clusters per box (by the box holding most of their points).
  std::vector<std::vector<std::pair<std::vector<Point>, double>>> clusters_of_box(matches.size());
  for (const std::vector<int>& members : clusters) {
    if (static_cast<int>(members.size()) < o.min_cluster_points) continue;
    std::vector<Point> cluster;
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
      // One obstacle in the box: the paper's one candidate over all the box's points, with the
      // ground-relative height (max Zw - local ground under the cluster).
      std::vector<Point> box_points;
      for (const Point& p : points) {
        if (p.box == static_cast<int>(b)) box_points.push_back(p);
      }
      ObstacleCandidate c;
      if (Candidate(box_points, matches[b], clusters_of_box[b][0].second, false, MinPoints(false), &c)) {
        out.candidates.push_back(c);
        has_cluster[b] = 1;
        continue;
      }
    }
    // Several obstacles in one box (a rock among gravel, the far band): one candidate each.
    for (const auto& [cluster, ground_z] : clusters_of_box[b]) {
      ObstacleCandidate c;
      if (Candidate(cluster, matches[b], ground_z, true, MinPoints(true), &c)) {
        out.candidates.push_back(c);
        has_cluster[b] = 1;
      }
    }
  }
  // The ground points of each box without a cluster: one low candidate (Eq. 11 frees its cells),
  // height = its highest point above the local ground. Boxes with clusters give only those, one
  // candidate per obstacle as the paper's one per box.
  std::vector<std::vector<int>> ground_of_box(matches.size());
  for (int i = 0; i < n; ++i) {
    if (!elevated[i]) ground_of_box[points[i].box].push_back(i);
  }
  for (std::size_t b = 0; b < matches.size(); ++b) {
    if (has_cluster[b]) continue;
    std::vector<Point> box_points;
    double highest = -1e300, at_ground = 0;
    for (int i : ground_of_box[b]) {
      box_points.push_back(points[i]);
      if (points[i].p_site.z() - ground[i] > highest) {
        highest = points[i].p_site.z() - ground[i];
        at_ground = ground[i];
      }
    }
    ObstacleCandidate c;
    if (!box_points.empty() && Candidate(box_points, matches[b], at_ground, false, MinPoints(false), &c)) {
      c.height_m = std::max(0.0, highest);
      out.candidates.push_back(c);
    }
  }
}


std::vector<ObstacleDetector::Impl::Point> ObstacleDetector::Impl::DensePoints(const cv::Mat& left,
                                                                              const cv::Mat& right,
                                                                              const cv::Mat& depth_left_m,
                                                                              const std::vector<BoxMatch>& matches,
                                                                              Workload& work) const {
  const DetectorOptions& o = options;
  std::vector<Point> points;
  if (matches.empty() && !o.dense_whole_image) return points;
  cv::Mat left_rect = left, right_rect = right;
  if (remap) {
    cv::remap(left, left_rect, map_left_1, map_left_2, cv::INTER_LINEAR);
    cv::remap(right, right_rect, map_right_1, map_right_2, cv::INTER_LINEAR);
  }
  // Block matching on the rows of the boxes only, the pair padded on the left by the disparity
  // range so that boxes at the left border get disparities too (StereoBM leaves that many columns
  // invalid).
  int y0 = left.rows, y1 = 0;
  for (const BoxMatch& m : matches) {
    y0 = std::min(y0, m.box.y);
    y1 = std::max(y1, m.box.br().y);
  }
  if (o.dense_whole_image) y0 = 0, y1 = left.rows;
  const int half = o.dense_block_px / 2 + 1;
  y0 = std::max(0, y0 - half);
  y1 = std::min(left.rows, y1 + half);
  if (y1 - y0 < o.dense_block_px) return points;
  const int pad = dense_disparities + half;
  cv::Mat disparity;  // rows y0..y1, columns padded by `pad` on the left
  const RectifiedStereo rect{rect_fx, rect_fy, rect_cx_left, rect_cx_right, rect_cy, rect_baseline_m};
  if (depth_left_m.empty()) {
    cv::Mat left_band, right_band;
    cv::copyMakeBorder(left_rect.rowRange(y0, y1), left_band, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(right_rect.rowRange(y0, y1), right_band, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    block_matcher->compute(left_band, right_band, disparity);  // CV_16S, disparity x 16, < 0 invalid
    work.disparity_ops += static_cast<std::int64_t>(left_band.total()) * dense_disparities;
  } else {
    // The given depth in StereoBM's encoding (rectified rig: the rectified image is the left image).
    disparity.create(y1 - y0, left.cols + pad, CV_16S);
    disparity.setTo(-16);
    for (int v = y0; v < y1; ++v) {
      const float* z = depth_left_m.ptr<float>(v);
      std::int16_t* row = disparity.ptr<std::int16_t>(v - y0) + pad;
      for (int u = 0; u < left.cols; ++u) {
        if (z[u] > 0) row[u] = cv::saturate_cast<std::int16_t>(16 * rect.DisparityOfDepth(z[u]));
      }
    }
  }
  const double max_depth_m = std::min(o.dense_max_depth_m, o.zero_confidence_depth_m);
  // Left-border pixels whose ground the right camera does not see: their matches are false. Such
  // points fell metres below the ground and, taken as the local ground, made the real ground around
  // them look 0.5-3.6 m tall (most of katwijk's false obstacles at 2-5 m).
  auto sample = [&](const cv::Rect& region, int stride, const cv::Mat* box_of_pixel, int box) {
    for (int v = region.y + stride / 2; v < region.br().y; v += stride) {
      const std::int16_t* row = disparity.ptr<std::int16_t>(v - y0) + pad;
      for (int u = region.x + stride / 2; u < region.br().x; u += stride) {
        if (row[u] <= 0) continue;
        if (u < dense_disparities && !ground_plane.SeenByRight(u, v)) continue;
        const std::optional<Eigen::Vector3d> point = rect.PointOfDisparity(u, v, row[u] / 16.0);
        if (!point || point->z() > max_depth_m) continue;
        const Eigen::Vector3d& p_rect = *point;
        Point p;
        p.p_left = R_left_rect * p_rect;
        p.v_px = v;
        p.u_px = u;
        p.disparity_px = static_cast<int>(std::lround(row[u] / 16.0));
        p.box = box_of_pixel ? box_of_pixel->at<int>(v, u) : box;
        points.push_back(p);
      }
    }
  };
  if (o.dense_whole_image) {
    cv::Mat box_of_pixel(left.rows, left.cols, CV_32S, cv::Scalar(-1));
    for (std::size_t i = 0; i < matches.size(); ++i) box_of_pixel(matches[i].box).setTo(static_cast<int>(i));
    sample(cv::Rect(0, 0, left.cols, left.rows), o.dense_stride_px, &box_of_pixel, -1);
  } else {
    for (std::size_t i = 0; i < matches.size(); ++i) {
      const cv::Rect box = matches[i].box & cv::Rect(0, y0, left.cols, y1 - y0);
      const int stride = std::max(o.dense_stride_px, static_cast<int>(std::ceil(std::sqrt(
                                                         static_cast<double>(box.area()) / o.dense_max_points_per_box))));
      sample(box, stride, nullptr, static_cast<int>(i));
    }
  }
  work.points_triangulated += static_cast<int>(points.size());
  return points;
}

void ObstacleDetector::Impl::DenseClusters(const std::vector<BoxMatch>& matches, const std::vector<Point>& points,
                                           const Eigen::Vector2d& camera_xy, FrameDetections& out) const {
  const DetectorOptions& o = options;
  const int n = static_cast<int>(points.size());
  if (n == 0) return;
  // Cells of dense_cell_m in the site frame over the points' extent.
  const double g = o.dense_cell_m;
  double x_min = 1e300, y_min = 1e300, x_max = -1e300, y_max = -1e300;
  for (const Point& p : points) {
    x_min = std::min(x_min, p.p_site.x());
    y_min = std::min(y_min, p.p_site.y());
    x_max = std::max(x_max, p.p_site.x());
    y_max = std::max(y_max, p.p_site.y());
  }
  const int nx = static_cast<int>((x_max - x_min) / g) + 1, ny = static_cast<int>((y_max - y_min) / g) + 1;
  std::vector<int> cell_of_point(n), cell_index(static_cast<std::size_t>(nx) * ny, -1);
  struct Cell {
    int ix, iy;
    std::vector<int> members;
    double z_median = 0, depth_m = 0, ground_z = 0;
  };
  std::vector<Cell> cells;
  for (int i = 0; i < n; ++i) {
    const int ix = static_cast<int>((points[i].p_site.x() - x_min) / g);
    const int iy = static_cast<int>((points[i].p_site.y() - y_min) / g);
    int& c = cell_index[static_cast<std::size_t>(iy) * nx + ix];
    if (c < 0) {
      c = static_cast<int>(cells.size());
      cells.push_back({ix, iy, {}});
    }
    cells[c].members.push_back(i);
    cell_of_point[i] = c;
  }
  std::vector<double> zs;
  for (Cell& cell : cells) {
    zs.clear();
    double depth_sum = 0;
    for (int i : cell.members) {
      zs.push_back(points[i].p_site.z());
      depth_sum += points[i].p_left.norm();
    }
    cell.z_median = QuantileInPlace(zs, 0.5);
    cell.depth_m = depth_sum / cell.members.size();
  }
  auto link_m = [&](double depth_m) { return o.cluster_link_m + o.cluster_link_per_m2 * depth_m * depth_m; };
  // Local ground of every cell: the ground_percentile of the median z of the cells within
  // ground_radius_m (widened by the stereo depth error), as the corner path's per-point ground.
  // (The cells' 10th percentile instead: the same f1_5 on tenerife s1, 2 cm high on the rotated
  // rig's test box.) Evaluated once per block of kBlock x kBlock cells, around the block's centre
  // cell with the radius of the first of its cells met (the ground varies little over 15 cm; per
  // cell this step took 2/3 of the detector's time).
  constexpr int kBlock = 3;
  const int nbx = (nx + kBlock - 1) / kBlock, nby = (ny + kBlock - 1) / kBlock;
  std::vector<double> block_ground(static_cast<std::size_t>(nbx) * nby, std::numeric_limits<double>::quiet_NaN());
  for (Cell& cell : cells) {
    double& ground = block_ground[static_cast<std::size_t>(cell.iy / kBlock) * nbx + cell.ix / kBlock];
    if (std::isnan(ground)) {
      const int cx = std::min(nx - 1, cell.ix / kBlock * kBlock + kBlock / 2);
      const int cy = std::min(ny - 1, cell.iy / kBlock * kBlock + kBlock / 2);
      const double radius = o.ground_radius_m + link_m(cell.depth_m) - o.cluster_link_m;
      const int reach = static_cast<int>(radius / g);
      zs.clear();
      for (int iy = std::max(0, cy - reach); iy <= std::min(ny - 1, cy + reach); ++iy) {
        for (int ix = std::max(0, cx - reach); ix <= std::min(nx - 1, cx + reach); ++ix) {
          const int c = cell_index[static_cast<std::size_t>(iy) * nx + ix];
          if (c < 0 || (ix - cx) * (ix - cx) + (iy - cy) * (iy - cy) > reach * reach) continue;
          zs.push_back(cells[c].z_median);
        }
      }
      ground = QuantileInPlace(zs, o.ground_percentile);  // zs holds at least the cell itself
    }
    cell.ground_z = ground;
  }
  // Elevated cells (holding points higher than ElevationThresholdM above their ground) linked within
  // the cluster distance: the clusters (union-find).
  std::vector<char> elevated(n, 0), cell_elevated(cells.size(), 0);
  const double camera_height_m = ground_plane.camera_height_m, fb = rect_fx * rect_baseline_m;
  for (int i = 0; i < n; ++i) {
    elevated[i] = points[i].p_site.z() - cells[cell_of_point[i]].ground_z >
                  ElevationThresholdM(o, points[i].p_left.norm(), camera_height_m, fb);
    if (elevated[i]) cell_elevated[cell_of_point[i]] = 1;
  }
  UnionFind sets(static_cast<int>(cells.size()));
  // The link is an ellipse: link_m(depth) along the camera's ray, where the depth error grows as
  // Z^2, but only cluster_link_m plus a few pixels' footprint across it, where the error is a
  // pixel's. (Isotropic, far rocks merged with each other and with the ground's noise into
  // clusters metres long whose centroid lay on none of them.)
  for (std::size_t a = 0; a < cells.size(); ++a) {
    if (!cell_elevated[a]) continue;
    const double along_m = link_m(cells[a].depth_m);
    const Eigen::Vector2d ray =
        Eigen::Vector2d(x_min + (cells[a].ix + 0.5) * g, y_min + (cells[a].iy + 0.5) * g) - camera_xy;
    // A cell within the link of the camera has no ray direction to speak of: a circle there.
    const double across_m = ray.norm() > along_m ? std::min(along_m, o.cluster_link_m + o.cluster_link_across_px *
                                                                         cells[a].depth_m / rig.left.fx)
                                                 : along_m;
    const Eigen::Vector2d along_dir = ray.norm() > 0 ? Eigen::Vector2d(ray.normalized()) : Eigen::Vector2d::UnitX();
    const int reach = static_cast<int>(along_m / g);
    for (int iy = std::max(0, cells[a].iy - reach); iy <= std::min(ny - 1, cells[a].iy + reach); ++iy) {
      for (int ix = std::max(0, cells[a].ix - reach); ix <= std::min(nx - 1, cells[a].ix + reach); ++ix) {
        const int b = cell_index[static_cast<std::size_t>(iy) * nx + ix];
        if (b < 0 || !cell_elevated[b]) continue;
        const Eigen::Vector2d offset = g * Eigen::Vector2d(ix - cells[a].ix, iy - cells[a].iy);
        const double along = offset.dot(along_dir) / along_m;
        const double across = (offset.x() * along_dir.y() - offset.y() * along_dir.x()) / across_m;
        if (along * along + across * across > 1 + 1e-9) continue;
        sets.Union(static_cast<int>(a), b);
      }
    }
  }
  std::vector<std::vector<int>> clusters(cells.size());
  for (int i = 0; i < n; ++i) {
    if (elevated[i]) clusters[sets.Find(cell_of_point[i])].push_back(i);
  }
  // One candidate per cluster, attached to the box holding most of its points; the height is
  // the height_quantile of the cluster's Zw above the median local ground under it.
  std::vector<char> has_cluster(matches.size(), 0);
  std::vector<int> votes(matches.size() + 1, 0);  // [0]: outside every box
  const int fewest_points = o.dense_min_points_range_m > 0 ? o.dense_min_points_far : o.dense_min_points;
  for (const std::vector<int>& members : clusters) {
    if (static_cast<int>(members.size()) < fewest_points) continue;
    std::vector<Point> cluster;
    std::vector<double> grounds, disparities;
    std::fill(votes.begin(), votes.end(), 0);
    cv::Rect pixels;
    for (int i : members) {
      cluster.push_back(points[i]);
      grounds.push_back(cells[cell_of_point[i]].ground_z);
      disparities.push_back(points[i].disparity_px);
      ++votes[points[i].box + 1];
      const cv::Rect px(points[i].u_px, static_cast<int>(points[i].v_px), 1, 1);
      pixels = pixels.empty() ? px : (pixels | px);
    }
    const int min_points = DenseClusterMinPoints(cluster, static_cast<int>(cluster.size()) - votes[0]);
    if (static_cast<int>(cluster.size()) < min_points) continue;
    const int box = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin()) - 1;
    BoxMatch own;  // a cluster outside the boxes: the box of its pixels, no NCC peak (0)
    if (box < 0) {
      own.box = pixels;
      own.box_right = pixels - cv::Point(static_cast<int>(QuantileInPlace(disparities, 0.5)), 0);
    }
    ObstacleCandidate c;
    if (Candidate(cluster, box < 0 ? own : matches[box], QuantileInPlace(grounds, 0.5), true, min_points, &c)) {
      out.candidates.push_back(c);
      if (box >= 0) has_cluster[box] = 1;
    }
  }
  // The ground points of each box without a cluster: one low candidate (Eq. 11 frees its cells).
  std::vector<std::vector<Point>> ground_of_box(matches.size());
  std::vector<double> highest(matches.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    const int b = points[i].box;
    if (b < 0 || elevated[i] || has_cluster[b]) continue;
    ground_of_box[b].push_back(points[i]);
    highest[b] = std::max(highest[b], points[i].p_site.z() - cells[cell_of_point[i]].ground_z);
  }
  for (std::size_t b = 0; b < matches.size(); ++b) {
    ObstacleCandidate c;
    if (!ground_of_box[b].empty() && Candidate(ground_of_box[b], matches[b], 0.0, false, MinPoints(false), &c)) {
      c.height_m = highest[b];
      out.candidates.push_back(c);
    }
  }
}

}  // namespace rovernav::hazard
