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

// The detector's settings, one struct per step of section 2.2 and of the two point back-ends.
struct DetectorOptions {
  SegmentationOptions segmentation;  // 2.1

  // 2.2.1 obstacle stereo matching (cv::matchTemplate, TM_CCOEFF_NORMED = Eq. 2).
  struct Matching {
    double min_depth_m = 1.0;  // nearest obstacle searched: sets the disparity band width
    int band_margin_px = 6;    // rows above/below and columns right of the box also searched
    double min_ncc = 0.5;      // best R(u, v) below this: the box has no right counterpart
  } matching;

  // 2.2.2 corner points: the paper's back-end, used when dense.enabled is off.
  struct Corners {
    int fast_threshold = 15;        // FAST intensity threshold
    int max_corners_per_box = 600;  // strongest FAST corners kept per box and image (150 kept the
                                    // bright pebbles only in gravel boxes, not the darker rock)
    double descriptor_size_px = 9;  // keypoint size handed to the SIFT descriptor
    double ratio = 0.8;             // Lowe's ratio test: best / second-best distance below this
    bool subpixel_refine = true;    // refine the right point by a 9x9 NCC parabola fit (not in the paper)
    double max_reprojection_px = 1.5;  // triangulated points with a larger mean error are dropped
  } corners;

  // Dense disparity (not in the paper, whose 2.2.2 triangulates FAST corners): on the
  // gravel-textured rocks of the simulated scenes few corners triangulate and a rock's top is
  // rarely one, so Eq. 4's max Zw is underestimated. With this on, block matching (cv::StereoBM on
  // the rectified pair) gives a disparity for every pixel, a grid of them (every pixel, or the
  // boxes' only) is triangulated, and the ground-relative clusters are formed from those points
  // on clusters.cell_m cells; FAST + SIFT are skipped. With clusters off, the paper's per-box
  // Eq. 4 runs on the dense points (quantiles for max / min Zw).
  struct Dense {
    bool enabled = true;
    // The disparity: cv::StereoBM (SAD block matching) or cv::StereoSGBM (semi-global matching,
    // Hirschmueller's 5-path variant with a block_px window; issue 28).
    enum class Matcher { kBlockMatching, kSemiGlobal };
    Matcher matcher = Matcher::kBlockMatching;
    int sgbm_block_px = 5;         // StereoSGBM window (odd, 1..11)
    double min_depth_m = 0.5;      // nearest point searched by block matching (the ground at the
                                   // image bottom is nearer than matching.min_depth_m)
    double max_depth_m = 15;       // farther points dropped (the grid's triangle is 10 m deep;
                                   // noise clusters at 19 m on flat ground otherwise)
    int block_px = 9;              // StereoBM SAD window (odd, 5..51)
    int uniqueness_percent = 25;   // StereoBM uniqueness ratio (15, 20, 35 scored lower on tenerife s1)
    int texture_threshold = 10;    // StereoBM: windows with less texture give no disparity
    int stride_px = 2;             // every n-th pixel of a box in both directions ...
    int max_points_per_box = 600;  // ... widened so that one box gives at most about this many
    bool whole_image = true;       // points from every pixel, not only the boxes' (obstacles the
                                   // segmentation missed get a box of their own pixels; boxes
                                   // only: f1_5 0.33 against 0.56 on tenerife s1)
    int min_points = 20;           // candidates.min_points and clusters.min_points of the dense
                                   // path (5, 8, 12 and 30 scored lower on tenerife s1) ...
    double min_points_range_m = 6; // ... up to this range; beyond it a cluster lying mostly inside
    int min_points_far = 6;        // the segmentation's boxes needs only min_points
                                   // (range_m / range)^2, at least this many: a rock's pixels fall
                                   // as 1/range^2 (0 range: fixed minimum)
    double height_quantile = 0.97; // Eq. 4 on dense points: max Zw taken as this quantile (mismatches)
  } dense;

  // Ground-relative clusters (not in the paper, which takes Eq. 4 over a whole box): on
  // gravel-rich ground a segmented box holds a rock and much ground, so max Zw - min Zw over the
  // box's points is the ground's relief. With this on, the frame's triangulated points are split
  // into points above the local ground (the low percentile of the points around them) and ground
  // points; the elevated points are clustered in the site frame and each cluster is a candidate
  // whose Eq. 4 height is max Zw - local ground; each box's ground points form one low (free)
  // candidate.
  struct Clusters {
    bool enabled = true;
    double ground_radius_m = 0.6;    // local ground: points within this horizontal radius ...
    double ground_percentile = 0.1;  // ... their z at this quantile
    int ground_min_points = 6;       // fewer neighbours: the frame's robust plane instead (corners)
    double min_elevation_m = 0.05;   // points higher than this above the ground are obstacle points ...
    double elevation_noise_px = 0.45;  // ... and than elevation_sigmas x the vertical error of a point
    double elevation_sigmas = 2;       // for this disparity error (dense; see ElevationThresholdM)
    double link_m = 0.1;             // obstacle points closer than this (horizontally) link (0.15
                                     // joined katwijk's speckle into large false obstacles) ...
    double link_per_m2 = 0.004;      // ... plus this times depth^2 (stereo depth error grows as
                                     // Z^2) along the camera's ray (dense) ...
    double link_across_px = 4;       // ... and across it link_m plus this many pixels' footprint
    double same_box_link_m = 0.8;    // points of one segmented box link up to this distance (corners)
    int min_points = 2;              // smaller clusters are dropped (corners; >= candidates.min_points)
    double cell_m = 0.05;            // dense: local ground and clusters on cells of this side
  } clusters;

  // 2.2.3 height and confidences.
  struct Candidates {
    double outlier_sigmas = 2.0;   // n: points with |D - mean(D)| > n sigma(D) are removed (Eq. 3)
    int min_points = 2;            // candidates with fewer surviving points are dropped (4 before
                                   // the ground-relative clusters; rocks get few corners)
    double full_confidence_depth_m = 2.0;   // c_md = 1 up to this median depth ...
    double zero_confidence_depth_m = 20.0;  // ... falling linearly to 0 here
    double max_depth_std_m = 1.0;  // c_std = 1 - sigma_D / max_depth_std_m (clamped to [0, 1])
  } candidates;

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
  std::int64_t disparity_ops = 0;             // dense path: pixels x disparities of block matching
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
  // depth_left_m (diagnostics, dense path on a rectified rig only): a CV_32F z map of the left image
  // (0 = none) that replaces block matching, e.g. the simulator's truth, so that a run measures what
  // the rest of the detector achieves without stereo noise. Throws InputError when it cannot be used.
  FrameDetections Detect(const cv::Mat& left, const cv::Mat& right, const Rigid3d& T_site_body,
                         const cv::Mat& depth_left_m = cv::Mat()) const;

  const StereoRig& rig() const;
  const DetectorOptions& options() const;
  // True when Detect takes a depth_left_m: the dense path on a rig whose images are rectified.
  bool AcceptsDepthMaps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The rover's ground plane (body z = 0, between the wheels) as the rectified left camera sees it.
// Dense path: a left pixel near the left border whose ground lies outside the right image has no
// true match (whatever stands on that ground is nearer, so it is unseen too); block matching pairs
// it with the padding or with another place, and the point falls metres below the ground.
struct RectifiedGroundPlane {
  Eigen::Matrix3d R_body_rect = Eigen::Matrix3d::Identity();  // rectified left camera -> body
  double camera_height_m = 0;                                  // rectified camera centre above body z = 0
  double fx = 0, fy = 0, cx_left = 0, cx_right = 0, cy = 0, baseline_m = 0;
  // Disparity u_left - u_right (px) of the ground point seen at left pixel (u, v); NaN where the
  // ray does not reach the ground (at and above the horizon).
  double DisparityPx(double u, double v) const;
  // False when that ground point projects left of the right image's first column.
  bool SeenByRight(double u, double v) const;
};

// Dense path: the elevation above the local ground that makes a point an obstacle point at range_m
// from a camera camera_height_m above the ground (not in the paper). A disparity error of sigma_d
// px moves a ground point along its ray by range^2 sigma_d / (f B), which is range h sigma_d / (f B)
// vertically. With a fixed 5 cm, the ground's noise beyond 8 m was "elevated", and it chained the
// far rocks along the ray into clusters metres long. Their depth spread then gave c_std = 0.
// Returns max(min_elevation_m, elevation_sigmas x that vertical error).
double ElevationThresholdM(const DetectorOptions::Clusters& options, double range_m, double camera_height_m,
                           double focal_times_baseline_px_m);

// Eq. 5: the harmonic mean of the three confidences (0 when any of them is 0).
double HarmonicConfidence(double c_md, double c_std, double c_v);

}  // namespace rovernav::hazard
