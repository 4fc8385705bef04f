#pragma once
// Space-sweep dense stereo on unrectified pairs (000_a9c6031ef00979ae.txt section 3.1, after the
// paper's references [6] Collins and [7] Gallup et al.): a family of planes is swept through the
// scene, the right image is warped onto the left through each plane's homography, and the
// photo-consistency of the two is measured over a window. Depth comes out directly, not disparity.
//
// Memory: the sweep streams rows; it holds O(width x planes) cost and path buffers (about
// 12 x width x planes x 2 bytes), never the whole cost volume. Aggregation is semi-global over
// five paths (left, right, up-left, up, up-right), the single-pass variant of Hirschmueller's SGM,
// or over all eight (aggregation_paths), which holds the volume (4 x width x height x planes bytes).
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/stereo_rig.h"

namespace rovernav::stereo {

enum class PlaneFamily {
  kFrontoParallel,  // planes z = const in the left camera frame
  kGroundParallel,  // planes parallel to the ground plane (the paper's accuracy gain, section 3.1)
};

enum class CostKind {
  kZncc,  // cost = (1 - ZNCC) * 512, robust to gain and offset changes
  kSad,   // cost = mean absolute difference * 4 (grey levels 0..255)
};

// The ground plane in the left camera frame: points p with up.dot(p) = -camera_height_m.
struct GroundPlane {
  Eigen::Vector3d up_left{0, -1, 0};  // unit normal pointing away from the ground (camera y is down)
  double camera_height_m = 1.0;       // distance of the left camera centre above the ground
};

struct SweepOptions {
  PlaneFamily family = PlaneFamily::kFrontoParallel;  // which plane family is swept
  double min_depth_m = 0.5;         // fronto-parallel: nearest plane
  double max_depth_m = 10.0;        // fronto-parallel: farthest plane
  GroundPlane ground;               // ground-parallel: the ground plane in the left camera frame
  double min_height_m = -0.5;       // ground-parallel: lowest plane above the ground (negative: below)
  double max_height_m = 0.5;        // ground-parallel: highest plane above the ground
  int num_planes = 64;              // planes, evenly spaced in inverse distance (even disparity steps)
  int pyramid_level = 0;            // 0 full resolution, 1 half, ... (the anytime knob, section 3.1)
  int window_size = 5;              // odd side of the photo-consistency window, pixels
  CostKind cost = CostKind::kZncc;  // photo-consistency measure
  int max_cost = 1024;              // costs are truncated here (cost units, see CostKind)
  bool aggregate = true;            // semi-global aggregation over the sweep volume; off = plain WTA
  int p1 = 64;                      // SGM penalty for a one-plane step (cost units)
  int p2 = 1024;                    // SGM penalty for a larger step (cost units)
  // SGM paths: 5 (left, right, up-left, up, up-right) in one top-down pass over streamed rows, or
  // all 8 (Hirschmueller 2008), which holds the whole volume twice (W x H x planes x 4 bytes).
  int aggregation_paths = 5;
  double uniqueness_ratio = 0.05;   // best cost must beat every non-neighbouring plane by this fraction
  double min_texture_std = 2.0;     // left windows with a grey-level std below this are invalid
  bool occlusion_check = true;      // invalidate pixels hidden in the right view (z-buffer test)
  double occlusion_max_planes = 1.0;  // z-buffer: hidden this many planes behind its right pixel's nearest
  bool left_right_check = true;     // sweep again from the right camera, keep consistent pixels (2x time)
  bool fill_unobserved = false;     // keep pixels whose best plane falls outside the right image
  double left_right_max_planes = 2.0;  // left-right check: inverse depths agree within this many plane steps
  // Sub-plane refinement (sub_plane.h): the raw ZNCC window re-evaluated at sub-plane positions
  // within one plane of the aggregated winner (coarse samples 2 x refine_step_px of image motion
  // apart, then the half-steps around the best), parabola through the best three samples,
  // refine_step_px apart. Left-reference sweep only. 0 = off: the parabola on the three
  // aggregated costs only (the default here; `rovernav map` turns it on).
  double refine_step_px = 0.0;
  // The refinement's window (odd; 0: window_size). The aggregation needs a wide window where the
  // ground texture is fine for the near field; the refinement, within one plane of a winner the
  // wide window chose, keeps its accuracy with a small one, at a fraction of its cost (window^2).
  int refine_window_size = 0;
  bool refine_reject_at_edge = true;  // raw optimum at the end of the +-1 plane interval: invalid
  double min_refined_zncc = -1.0;     // refined ZNCC below this: invalid (-1 = keep all)
  int speckle_max_px = 0;             // speckle removal: regions smaller than this are invalid (0 = off)
  double speckle_max_diff_planes = 1.0;  // neighbours within this many planes belong to one region
  // Hole filling after every check (sub_plane.h FillHoles): an invalid pixel whose ray meets the
  // planes takes its neighbours' winner when valid ones lie within fill_max_px along at least
  // fill_min_directions of eight directions and span at most fill_max_spread_planes. Filled
  // pixels get confidence 0: interpolated, not measured.
  int fill_max_px = 0;  // 0 = off
  int fill_min_directions = 6;
  double fill_max_spread_planes = 4.0;
  // Median filter of the winners after filling (sub_plane.h MedianFilterPlanes): window 3 or 5 px,
  // `median_passes` times; invalid pixels stay invalid. 0 = off.
  int median_px = 0;
  int median_passes = 1;

  std::string Validate() const;  // empty when valid
};

// What the sweep evaluated (consumed by the onboard timing model).
struct SweepWorkload {
  std::int64_t pixel_planes = 0;  // pixels x planes evaluated (both sweeps with left_right_check)
  int window_size = 0;
  int pyramid_level = 0;
  int width = 0, height = 0;      // image size at the pyramid level
  int num_planes = 0;
  bool aggregated = false;
  bool rectified_fast_path = false;  // every homography was an integer shift: no resampling
};

struct DepthResult {
  cv::Mat depth_m;     // CV_32F, z in the left camera frame, NaN where invalid
  cv::Mat confidence;  // CV_32F in [0, 1]: relative margin of the best cost over the runner-up
  cv::Mat plane;       // CV_32F, sub-plane index of the winner (NaN where invalid)
  // The camera that depth_m is defined on: the undistorted left camera at the pyramid level.
  PinholeIntrinsics camera;
  Eigen::Vector3d plane_normal_left = Eigen::Vector3d::UnitZ();  // planes: normal . p = distance
  std::vector<double> plane_distance_m;                          // one per plane
  SweepWorkload workload;
  int valid_pixels = 0;
  int invalid_texture = 0, invalid_unique = 0, invalid_occluded = 0, invalid_unobserved = 0;
  int invalid_refine = 0;   // of invalid_unique: refinement's edge or low-score tests (left sweep)
  int invalid_speckle = 0;  // of invalid_unique: removed as speckles
  // Of the invalid ones above (the counts are the checks' verdict): filled from their neighbours
  // after the checks (confidence 0, a depth in depth_m).
  int filled_pixels = 0;
};

class SpaceSweep {
 public:
  explicit SpaceSweep(SweepOptions options);  // throws std::invalid_argument when !Validate().empty()
  const SweepOptions& options() const { return options_; }

  // left, right: 8-bit grey or BGR images of the rig's left and right cameras (distorted, as
  // taken). Throws InputError when image sizes disagree with the rig or the rig is invalid.
  DepthResult Run(const cv::Mat& left, const cv::Mat& right, const StereoRig& rig) const;

 private:
  SweepOptions options_;
};

// Homography from the undistorted left image to the undistorted right image induced by the plane
// normal . p_left = distance_m: H = K_r (R + t n^T / d) K_l^-1.
Eigen::Matrix3d PlaneHomography(const Eigen::Matrix3d& K_left, const Eigen::Matrix3d& K_right,
                                const Rigid3d& T_right_left, const Eigen::Vector3d& normal_left,
                                double distance_m);

// Intrinsics of a camera after `level` halvings by cv::pyrDown (pixel centres kept consistent).
PinholeIntrinsics IntrinsicsAtLevel(const PinholeIntrinsics& intrinsics, int level);

}  // namespace rovernav::stereo
