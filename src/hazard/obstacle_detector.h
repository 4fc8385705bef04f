#pragma once
// The stereo obstacle detector of 001_e93c7ad28761889e.txt section 2: segmentation of the left
// image (2.1), NCC matching of each box in a band of the right image (2.2.1, Eq. 2), FAST corners
// with SIFT descriptors and a brute-force ratio-test matcher inside the matched boxes (2.2.2),
// triangulation, n-sigma depth outlier removal (Eq. 3), height (Eq. 4) and confidences (Eq. 5).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/stereo_rig.h"
#include "geometry/transform.h"
#include "hazard/segmentation.h"

namespace rovernav::hazard {

struct DetectorOptions {
  SegmentationOptions segmentation;
  // 2.2.1 obstacle stereo matching (cv::matchTemplate, TM_CCOEFF_NORMED = Eq. 2).
  double min_depth_m = 1.0;       // nearest obstacle searched: sets the disparity band width
  int band_margin_px = 6;         // rows above/below and columns right of the box also searched
  double min_ncc = 0.5;           // best R(u, v) below this: the box has no right counterpart
  // 2.2.2 features.
  int fast_threshold = 15;        // FAST intensity threshold
  int max_corners_per_box = 600;  // strongest FAST corners kept per box and image (150 kept the
                                  // bright pebbles only in gravel boxes, not the darker rock)
  double descriptor_size_px = 9;  // keypoint size handed to the SIFT descriptor
  double ratio = 0.8;             // Lowe's ratio test: best / second-best distance below this
  bool subpixel_refine = true;    // refine the right point by a 9x9 NCC parabola fit (not in the paper)
  double max_reprojection_px = 1.5;  // triangulated points with a larger mean error are dropped
  // 2.2.3 height and confidences.
  double outlier_sigmas = 2.0;    // n: points with |D - mean(D)| > n sigma(D) are removed
  int min_points = 2;             // candidates with fewer surviving points are dropped (4 before
                                  // the ground-relative clusters; rocks get few corners)
  double full_confidence_depth_m = 2.0;  // c_md = 1 up to this median depth ...
  double zero_confidence_depth_m = 20.0; // ... falling linearly to 0 here
  double max_depth_std_m = 1.0;   // c_std = 1 - sigma_D / max_depth_std_m (clamped to [0, 1])
  // Ground-relative clusters (not in the paper, which takes Eq. 4 over a whole box): on gravel-rich
  // ground a segmented box holds a rock and much ground, so max Zw - min Zw over the box's points is
  // the ground's relief. With this on, the frame's triangulated points are split into points above
  // the local ground (the low percentile of the points around them) and ground points; the
  // elevated points are clustered in the site frame and each cluster is a candidate whose Eq. 4
  // height is max Zw - local ground; each box's ground points form one low (free) candidate.
  bool ground_relative_clusters = true;
  double ground_radius_m = 0.6;        // local ground: points within this horizontal radius ...
  double ground_percentile = 0.1;      // ... their z at this quantile
  int ground_min_points = 6;           // fewer neighbours: the frame's robust plane instead
  double min_elevation_m = 0.05;       // points higher than this above the ground are obstacle points
  double cluster_link_m = 0.15;        // obstacle points closer than this (horizontally) link ...
  double cluster_link_per_m2 = 0.004;  // ... plus this times depth^2 (stereo depth error grows as Z^2)
  double same_box_link_m = 0.8;        // points of one segmented box link up to this distance
  int min_cluster_points = 2;          // smaller clusters are dropped (mismatches); >= min_points

  std::string Validate() const;  // empty when valid
};

// Operation counts of one Detect call (consumed by the timing model).
struct Workload {
  std::int64_t pixels_filtered = 0;           // pixels x channels through segmentation steps 3a-3d
  int boxes = 0;                              // boxes out of segmentation
  int boxes_matched = 0;                      // boxes whose NCC peak passed min_ncc
  std::int64_t template_match_area_px = 0;    // right-image band pixels searched, summed over boxes
  std::int64_t template_match_ops = 0;        // positions x template pixels (Eq. 2 products)
  int fast_corners = 0;                       // FAST corners kept, left + right
  int descriptors = 0;                        // SIFT descriptors computed, left + right
  std::int64_t pairs_compared = 0;            // descriptor distances in the brute-force matcher
  int matches = 0;                            // pairs passing the ratio test
  int points_triangulated = 0;                // after the reprojection check
};

struct ObstacleCandidate {
  cv::Rect box_left;               // in left-image pixels (from segmentation)
  cv::Rect box_right;              // its NCC match in the right image
  double ncc = 0;                  // peak R(u, v) of Eq. 2
  Eigen::Vector3d position_site = Eigen::Vector3d::Zero();  // centroid of the inlier points
  double radius_m = 0;             // largest horizontal distance of an inlier point from the centroid
  double height_m = 0;             // Eq. 4: max Zw - min Zw over the inliers
  double median_depth_m = 0;       // mu_d
  double depth_std_m = 0;          // sigma_std of the inliers
  double c_md = 0, c_std = 0, c_v = 0;  // confidences of 2.2.3
  double c_h = 0;                  // Eq. 5, their harmonic mean
  int n_points = 0;                // inlier points behind the height
};

struct FrameDetections {
  std::vector<ObstacleCandidate> candidates;
  Workload workload;
};

class ObstacleDetector {
 public:
  // Throws InputError when the rig or the options are invalid.
  ObstacleDetector(const StereoRig& rig, const DetectorOptions& options);
  ~ObstacleDetector();
  ObstacleDetector(ObstacleDetector&&) noexcept;
  ObstacleDetector& operator=(ObstacleDetector&&) noexcept;

  // left/right: CV_8UC3 (BGR) or CV_8UC1 of the rig's size (throws InputError otherwise).
  // T_site_body: the rover pose at the frame. Not thread-safe (reuses its SIFT object).
  FrameDetections Detect(const cv::Mat& left, const cv::Mat& right, const Rigid3d& T_site_body) const;

  const StereoRig& rig() const;
  const DetectorOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Eq. 5: the harmonic mean of the three confidences (0 when any of them is 0).
double HarmonicConfidence(double c_md, double c_std, double c_v);

}  // namespace rovernav::hazard
