#include "hazard/obstacle_detector.h"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "geometry/rectified_stereo.h"
#include "hazard/detector_steps.h"

namespace rovernav::hazard {
namespace {

cv::Mat Grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

std::string ValidateMatching(const DetectorOptions::Matching& o) {
  if (!(o.min_depth_m > 0)) return "min_depth_m must be > 0";
  if (o.band_margin_px < 0) return "band_margin_px must be >= 0";
  if (!(o.min_ncc >= -1 && o.min_ncc <= 1)) return "min_ncc must be in [-1, 1]";
  return {};
}

std::string ValidateCorners(const DetectorOptions::Corners& o) {
  if (o.fast_threshold < 1 || o.fast_threshold > 255) return "fast_threshold must be in [1, 255]";
  if (o.max_corners_per_box < 1) return "max_corners_per_box must be >= 1";
  if (!(o.descriptor_size_px > 0)) return "descriptor_size_px must be > 0";
  if (!(o.ratio > 0 && o.ratio <= 1)) return "ratio must be in (0, 1]";
  if (!(o.max_reprojection_px > 0)) return "max_reprojection_px must be > 0";
  return {};
}

std::string ValidateDense(const DetectorOptions::Dense& o) {
  if (!(o.min_depth_m > 0)) return "min_depth_m must be > 0";
  if (!(o.max_depth_m > o.min_depth_m)) return "max_depth_m must be > min_depth_m";
  if (o.block_px < 5 || o.block_px > 51 || o.block_px % 2 == 0) return "block_px must be odd and in [5, 51]";
  if (o.sgbm_block_px < 1 || o.sgbm_block_px > 11 || o.sgbm_block_px % 2 == 0)
    return "sgbm_block_px must be odd and in [1, 11]";
  if (o.uniqueness_percent < 0 || o.uniqueness_percent > 100) return "uniqueness_percent must be in [0, 100]";
  if (o.texture_threshold < 0) return "texture_threshold must be >= 0";
  if (o.stride_px < 1) return "stride_px must be >= 1";
  if (o.max_points_per_box < 1) return "max_points_per_box must be >= 1";
  if (o.min_points < 2) return "min_points must be >= 2";
  if (!(o.min_points_range_m >= 0)) return "min_points_range_m must be >= 0";
  if (o.min_points_far < 2 || o.min_points_far > o.min_points) return "min_points_far must be in [2, min_points]";
  if (!(o.height_quantile > 0.5 && o.height_quantile <= 1)) return "height_quantile must be in (0.5, 1]";
  return {};
}

std::string ValidateClusters(const DetectorOptions::Clusters& o, int candidate_min_points) {
  if (!(o.ground_radius_m > 0)) return "ground_radius_m must be > 0";
  if (!(o.ground_percentile >= 0 && o.ground_percentile <= 1)) return "ground_percentile must be in [0, 1]";
  if (o.ground_min_points < 1) return "ground_min_points must be >= 1";
  if (!(o.min_elevation_m >= 0)) return "min_elevation_m must be >= 0";
  if (!(o.elevation_noise_px >= 0) || !(o.elevation_sigmas >= 0)) {
    return "elevation_noise_px and elevation_sigmas must be >= 0";
  }
  if (!(o.link_m > 0)) return "link_m must be > 0";
  if (!(o.link_per_m2 >= 0)) return "link_per_m2 must be >= 0";
  if (!(o.link_across_px >= 0)) return "link_across_px must be >= 0";
  if (!(o.same_box_link_m >= 0)) return "same_box_link_m must be >= 0";
  if (o.min_points < candidate_min_points) return "min_points must be >= candidates.min_points";
  if (!(o.cell_m > 0)) return "cell_m must be > 0";
  return {};
}

std::string ValidateCandidates(const DetectorOptions::Candidates& o) {
  if (!(o.outlier_sigmas > 0)) return "outlier_sigmas must be > 0";
  if (o.min_points < 2) return "min_points must be >= 2";
  if (!(o.full_confidence_depth_m >= 0 && o.zero_confidence_depth_m > o.full_confidence_depth_m))
    return "need 0 <= full_confidence_depth_m < zero_confidence_depth_m";
  if (!(o.max_depth_std_m > 0)) return "max_depth_std_m must be > 0";
  return {};
}

}  // namespace

std::string DetectorOptions::Validate() const {
  const std::pair<const char*, std::string> steps[] = {
      {"segmentation", segmentation.Validate()},
      {"matching", ValidateMatching(matching)},
      {"corners", ValidateCorners(corners)},
      {"dense", ValidateDense(dense)},
      {"clusters", ValidateClusters(clusters, candidates.min_points)},
      {"candidates", ValidateCandidates(candidates)},
  };
  for (const auto& [step, error] : steps) {
    if (!error.empty()) return std::string(step) + "." + error;
  }
  return {};
}

struct ObstacleDetector::Impl {
  StereoRig rig;
  DetectorOptions options;
  int max_disparity_px = 0;  // 2.2.1's band: the disparity of matching.min_depth_m
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  cv::BFMatcher matcher{cv::NORM_L2};
  std::optional<detail::DenseStereo> dense;  // the dense back-end, when options.dense.enabled

  // 2.2.2 and 2.2.3 on the corners of the matched boxes.
  void DetectOnCorners(const cv::Mat& left, const cv::Mat& right, const Rigid3d& T_site_left,
                       std::vector<detail::BoxMatch>& matches, FrameDetections& out) const;
  // The same on the dense points.
  void DetectOnDensePoints(const cv::Mat& left, const cv::Mat& right, const cv::Mat& depth_left_m,
                           const Rigid3d& T_site_left, const std::vector<detail::BoxMatch>& matches,
                           FrameDetections& out) const;
};

ObstacleDetector::ObstacleDetector(const StereoRig& rig, const DetectorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (const std::string e = rig.Validate(); !e.empty()) throw InputError("obstacle detector rig: " + e);
  if (const std::string e = options.Validate(); !e.empty()) throw InputError("obstacle detector options: " + e);
  impl_->rig = rig;
  impl_->options = options;
  impl_->max_disparity_px = static_cast<int>(std::ceil(rig.left.fx * rig.BaselineM() / options.matching.min_depth_m)) +
                            options.matching.band_margin_px;
  if (options.dense.enabled) impl_->dense = detail::SetUpDenseStereo(rig, options.dense);
}

ObstacleDetector::~ObstacleDetector() = default;
ObstacleDetector::ObstacleDetector(ObstacleDetector&&) noexcept = default;
ObstacleDetector& ObstacleDetector::operator=(ObstacleDetector&&) noexcept = default;
const StereoRig& ObstacleDetector::rig() const { return impl_->rig; }
const DetectorOptions& ObstacleDetector::options() const { return impl_->options; }
bool ObstacleDetector::AcceptsDepthMaps() const { return impl_->dense && !impl_->dense->remap; }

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
  const DetectorOptions& o = impl_->options;
  const SegmentationResult segmentation = Segment(left, o.segmentation);  // 2.1
  out.workload.pixels_filtered = segmentation.pixels_filtered;
  out.workload.boxes = static_cast<int>(segmentation.boxes.size());
  const cv::Mat left_grey = Grey(left), right_grey = Grey(right);
  const Rigid3d T_site_left = T_site_body * rig.T_body_left;
  std::vector<detail::BoxMatch> matches;
  for (const cv::Rect& box : segmentation.boxes) {
    std::optional<detail::BoxMatch> m =
        detail::MatchBox(left_grey, right_grey, box, impl_->max_disparity_px, o.matching, out.workload);
    if (!m) continue;
    // The corner path keeps the boxes with corners only; the dense points need none.
    if (!o.dense.enabled && !detail::FindCorners(left_grey, right_grey, o.corners, *m, out.workload)) continue;
    matches.push_back(std::move(*m));
  }
  if (o.dense.enabled) {
    impl_->DetectOnDensePoints(left_grey, right_grey, depth_left_m, T_site_left, matches, out);
  } else {
    impl_->DetectOnCorners(left_grey, right_grey, T_site_left, matches, out);
  }
  return out;
}

void ObstacleDetector::Impl::DetectOnDensePoints(const cv::Mat& left, const cv::Mat& right,
                                                 const cv::Mat& depth_left_m, const Rigid3d& T_site_left,
                                                 const std::vector<detail::BoxMatch>& matches,
                                                 FrameDetections& out) const {
  std::vector<detail::StereoPoint> points =
      detail::DensePoints(*dense, left, right, depth_left_m, matches, options, out.workload);
  for (detail::StereoPoint& p : points) p.p_site = T_site_left * p.p_left;
  if (options.clusters.enabled) {
    detail::DenseClusters(rig, *dense, matches, points, T_site_left.translation().head<2>(), options, out);
    return;
  }
  std::vector<std::vector<detail::StereoPoint>> of_box(matches.size());
  for (const detail::StereoPoint& p : points) of_box[p.box].push_back(p);
  for (std::size_t i = 0; i < matches.size(); ++i) {
    ObstacleCandidate c;  // the paper's 2.2.3 on the dense points: one candidate per box
    if (detail::MakeCandidate(of_box[i], matches[i], std::numeric_limits<double>::quiet_NaN(), false,
                              detail::MinPoints(options, false), options, rig.left.fy, &c)) {
      out.candidates.push_back(c);
    }
  }
}

void ObstacleDetector::Impl::DetectOnCorners(const cv::Mat& left, const cv::Mat& right, const Rigid3d& T_site_left,
                                             std::vector<detail::BoxMatch>& matches, FrameDetections& out) const {
  // SIFT descriptors of all boxes' corners at once per image (one Gaussian pyramid each).
  detail::DescribeCorners(*sift, left, matches, true);
  detail::DescribeCorners(*sift, right, matches, false);
  std::vector<detail::StereoPoint> all_points;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    std::vector<detail::StereoPoint> points =
        detail::TriangulateCorners(rig, matcher, left, right, matches[i], options.corners, out.workload);
    for (detail::StereoPoint& p : points) {
      p.p_site = T_site_left * p.p_left;
      p.box = static_cast<int>(i);
    }
    if (options.clusters.enabled) {
      all_points.insert(all_points.end(), points.begin(), points.end());
      continue;
    }
    ObstacleCandidate c;  // the paper's 2.2.3: one candidate per box
    if (detail::MakeCandidate(points, matches[i], std::numeric_limits<double>::quiet_NaN(), false,
                              detail::MinPoints(options, false), options, rig.left.fy, &c)) {
      out.candidates.push_back(c);
    }
  }
  if (options.clusters.enabled) detail::CornerClusters(rig, matches, all_points, options, out);
}

}  // namespace rovernav::hazard
