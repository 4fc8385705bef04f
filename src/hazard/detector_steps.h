#pragma once
// The steps of ObstacleDetector::Detect (001_e93c7ad28761889e.txt section 2.2), a file each:
// box matching (2.2.1, box_matching.cpp), the two point back-ends (2.2.2's corners,
// corner_points.cpp; dense disparity, dense_points.cpp), the ground-relative clusters of either
// (ground_clusters.cpp) and the candidates with their height and confidences (2.2.3,
// candidates.cpp). Internal to the hazard module: its interface is obstacle_detector.h.
#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <optional>
#include <vector>

#include "geometry/rectified_stereo.h"
#include "geometry/stereo_rig.h"
#include "hazard/obstacle_detector.h"

namespace rovernav::hazard::detail {

// One segmented box through 2.2.1 and, on the corner path, the FAST and SIFT steps of 2.2.2.
struct BoxMatch {
  cv::Rect box, box_right;
  double ncc = 0;
  std::vector<cv::KeyPoint> corners_left, corners_right;
  cv::Mat descriptors_left, descriptors_right;
};

// A triangulated point of the frame.
struct StereoPoint {
  Eigen::Vector3d p_left;
  double v_px;
  Eigen::Vector3d p_site = Eigen::Vector3d::Zero();
  int box = -1;  // index into the frame's BoxMatch list (-1: outside every box, dense whole image)
  int u_px = 0, disparity_px = 0;  // dense path
};

// The fewest points a candidate needs outside DenseClusterMinPoints: cluster, a ground-relative
// cluster's; else a box's.
inline int MinPoints(const DetectorOptions& o, bool cluster) {
  if (o.dense.enabled) return o.dense.min_points;
  return cluster ? o.clusters.min_points : o.candidates.min_points;
}

// --- 2.2.1 (box_matching.cpp) ---
// The right counterpart of `box`: the NCC peak (Eq. 2) in the band left of it that reaches
// max_disparity_px; nullopt for a flat template, a band narrower than the box or a peak below
// min_ncc.
std::optional<BoxMatch> MatchBox(const cv::Mat& left, const cv::Mat& right, const cv::Rect& box,
                                 int max_disparity_px, const DetectorOptions::Matching& o, Workload& work);

// --- 2.2.2 corner points (corner_points.cpp) ---
// FAST corners in both boxes of m; false when either box has fewer than two.
bool FindCorners(const cv::Mat& left, const cv::Mat& right, const DetectorOptions::Corners& o, BoxMatch& m,
                 Workload& work);
// SIFT descriptors of every box's corners on one image at once (one Gaussian pyramid).
void DescribeCorners(cv::Feature2D& sift, const cv::Mat& image, std::vector<BoxMatch>& matches, bool left_side);
// The corners' ratio-test matches, triangulated; those within max_reprojection_px.
std::vector<StereoPoint> TriangulateCorners(const StereoRig& rig, const cv::DescriptorMatcher& matcher,
                                            const cv::Mat& left, const cv::Mat& right, const BoxMatch& m,
                                            const DetectorOptions::Corners& o, Workload& work);

// --- dense points (dense_points.cpp) ---
// The dense back-end's rectified pair (the rig as it is when IsRectified, else cv::stereoRectify's
// with its remap tables) and its block matcher.
struct DenseStereo {
  bool remap = false;
  cv::Mat map_left_1, map_left_2, map_right_1, map_right_2;
  Eigen::Matrix3d R_left_rect = Eigen::Matrix3d::Identity();  // rectified left camera -> left camera
  RectifiedStereo rect;
  RectifiedGroundPlane ground_plane;  // the left-border visibility check, ElevationThresholdM's height
  int disparities = 0;                // multiple of 16
  cv::Ptr<cv::StereoMatcher> matcher;  // StereoBM or StereoSGBM (options.dense.matcher)
};
// InputError when rectification leaves the right camera left of the left one.
DenseStereo SetUpDenseStereo(const StereoRig& rig, const DetectorOptions::Dense& o);
// Block-matched points of the boxes (or of the whole image), left-camera frame (the caller fills
// p_site). depth_left_m (rectified rigs only): a z map replacing block matching.
std::vector<StereoPoint> DensePoints(const DenseStereo& stereo, const cv::Mat& left, const cv::Mat& right,
                                     const cv::Mat& depth_left_m, const std::vector<BoxMatch>& matches,
                                     const DetectorOptions& o, Workload& work);

// --- ground-relative clusters (ground_clusters.cpp) ---
// Corner path: the local ground of every point, single-linkage clusters of the elevated ones, and
// their candidates (one per box holding one cluster, else one per cluster; ground candidates).
void CornerClusters(const StereoRig& rig, const std::vector<BoxMatch>& matches, const std::vector<StereoPoint>& points,
                    const DetectorOptions& o, FrameDetections& out);
// Dense path: the same on cells of clusters.cell_m, with links elongated along the camera's ray.
// camera_xy: the left camera's site-frame (x, y), the origin of the rays along which depth errs.
void DenseClusters(const StereoRig& rig, const DenseStereo& stereo, const std::vector<BoxMatch>& matches,
                   const std::vector<StereoPoint>& points, const Eigen::Vector2d& camera_xy, const DetectorOptions& o,
                   FrameDetections& out);

// --- 2.2.3 (candidates.cpp) ---
// Eq. 3 removal over `points`, then the candidate of the survivors. ground_z: NaN for the paper's
// Eq. 4 (max Zw - min Zw), else the height is max Zw - ground_z. cluster: a ground-relative
// cluster, whose c_v compares its rows with those its height spans at its depth (fy_px). False
// when fewer than min_points survive.
bool MakeCandidate(const std::vector<StereoPoint>& points, const BoxMatch& m, double ground_z, bool cluster,
                   int min_points, const DetectorOptions& o, double fy_px, ObstacleCandidate* out);
// The fewest points a dense cluster needs; points_in_boxes of them lie in segmented boxes.
int DenseClusterMinPoints(const std::vector<StereoPoint>& cluster, int points_in_boxes, const DetectorOptions::Dense& o);

}  // namespace rovernav::hazard::detail
