#pragma once
// Bayesian occupancy grid of 001_e93c7ad28761889e.txt section 2.3: 10 x 10 cm cells in the site
// frame (ENU, x east, y north) holding log-odds (Eq. 8), updated per frame by Eq. 13 with the
// sensor model of Eqs. 10-12, only inside the camera's field-of-view triangle.
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/stereo_rig.h"
#include "geometry/transform.h"
#include "hazard/obstacle_detector.h"

namespace rovernav::hazard {

struct GridOptions {
  double resolution_m = 0.1;          // cell side (the paper's 10 x 10 cm)
  Eigen::Vector2d origin_xy_m{-50, -50};  // site-frame (x, y) of the grid's south-west corner
  int width_cells = 1000;             // along x (east)
  int height_cells = 1000;            // along y (north)
  double height_threshold_m = 0.15;   // obstacles taller than this are hazards (Eq. 10 vs Eq. 11)
  double height_sigma_m = 0.02;       // the height's measurement error: a candidate votes
                                      // (1 + c s) / 2 with s = erf((h - H) / (sqrt(2) sigma)), the
                                      // odds that its true height is above H; 0 = the paper's hard
                                      // switch between Eq. 10 (s = 1) and Eq. 11 (s = -1)
                                      // (0.03 and 0.05 scored lower on the simulated scenes)
  double height_bias_m = 0.01;        // added to a candidate's height before Eqs. 10-11 (not in the
                                      // paper): the detector's heights of 15-20 cm rocks are low by
                                      // a median 1-2 cm (the top's last rows); 0 = as measured
  double c_nd = 0.45;                 // Eq. 12: p(m_i | z_t, x_t) of observed cells without detection
                                      // (0.4 before the dense detector: far rocks, seen tall in a
                                      // few frames only, were erased by the frames that missed them)
  double prior_probability = 0.5;     // p(m_i); the paper's unknown prior
  double occupancy_threshold = 0.7;   // cells with p above this form the obstacle map ...
  int min_obstacle_cells = 3;         // ... when their 8-connected group has this many cells (not in
                                      // the paper): a rock taller than H = 15 cm with a height ratio
                                      // of at most 0.6 is 25 cm across, 5 cells; 1 = the paper's map
  double fov_depth_m = 10;            // height of the field-of-view triangle
  double min_footprint_radius_m = 0.05;  // a detection covers at least the cells within this radius
  double max_footprint_radius_m = 1.0;   // ... and at most those within this one
  double max_abs_log_odds = 20;       // clamp of l_i (keeps cells able to leave the map; not in the paper)

  std::string Validate() const;  // empty when valid
};

// What one Update did.
struct GridUpdate {
  int cells_in_fov = 0;        // cells updated (all inside the triangle)
  int cells_obstacle = 0;      // of which by Eq. 10
  int cells_free_detection = 0;  // by Eq. 11
  int cells_no_detection = 0;  // by Eq. 12
  int candidates_outside_fov = 0;  // candidates whose centroid cell is outside the triangle
};

struct GridCell {
  int ix = 0, iy = 0;
};

class OccupancyGrid {
 public:
  explicit OccupancyGrid(const GridOptions& options);  // throws InputError when invalid

  // One step of Eq. 13 over the field of view of rig's left camera at T_site_body.
  GridUpdate Update(const FrameDetections& detections, const Rigid3d& T_site_body, const StereoRig& rig);

  // Cells with p > occupancy_threshold in groups of min_obstacle_cells or more (the obstacle map),
  // by increasing iy then ix.
  std::vector<GridCell> ObstacleCells() const;
  // The same as CV_8U (row iy, col ix): 1 on the obstacle map, 0 elsewhere.
  cv::Mat ObstacleMask() const;

  // The field-of-view triangle (apex, far-left, far-right corners) in the site frame's (x, y).
  static std::vector<Eigen::Vector2d> FieldOfView(const Rigid3d& T_site_body, const StereoRig& rig,
                                                  double depth_m);
  // Whether site (x, y) lies in a FieldOfView triangle, its edges included: the one test of the
  // grid's update and of `eval hazard`'s obstacles in view.
  static bool InFieldOfView(const std::vector<Eigen::Vector2d>& fov, const Eigen::Vector2d& p);

  // The cells of the field of view's bounding box (clamped to the grid; empty when outside): the
  // only cells Update can change for this pose.
  cv::Rect FieldOfViewCells(const Rigid3d& T_site_body, const StereoRig& rig) const;
  // Cells `cells` as CV_32F log-odds, NaN where never observed (what the store keeps per frame).
  cv::Mat CropLogOdds(const cv::Rect& cells) const;
  // Writes a crop back (the non-NaN cells become observed with that log-odds): replaying the crops
  // of Update's frames in order rebuilds the grid, since cells outside a frame's box never change.
  // Throws InputError when the crop is not CV_32F of cells' size or cells leave the grid.
  void OverlayLogOdds(const cv::Rect& cells, const cv::Mat& log_odds);

  int width() const { return options_.width_cells; }
  int height() const { return options_.height_cells; }
  double resolution_m() const { return options_.resolution_m; }
  const Eigen::Vector2d& origin_xy_m() const { return options_.origin_xy_m; }
  const GridOptions& options() const { return options_; }
  bool Contains(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width() && iy < height(); }
  // Cell holding site point (x, y); false when outside the grid.
  bool CellOf(const Eigen::Vector2d& xy_m, GridCell* cell) const;
  Eigen::Vector2d CellCenter(int ix, int iy) const;
  double LogOdds(int ix, int iy) const { return log_odds_.at<double>(iy, ix); }
  double Probability(int ix, int iy) const;
  bool Observed(int ix, int iy) const { return observed_.at<std::uint8_t>(iy, ix) != 0; }
  // CV_64F, row iy (south first), col ix; every value a float32 (Update rounds), as the store keeps them.
  const cv::Mat& LogOddsMat() const { return log_odds_; }

  // CV_8U, rows north-up (row 0 = northmost): round(254 p) for observed cells (0 free .. 254
  // occupied), 205 for never-observed ones.
  cv::Mat ToProbabilityImage() const;
  // The same in map_saver's trinary convention for a map.yaml with negate: 0 (254 free, 0
  // occupied, 205 unknown), free below free_threshold, occupied on the obstacle map (cells above
  // occupancy_threshold in groups smaller than min_obstacle_cells are unknown).
  cv::Mat ToMapServerImage(double free_threshold = 0.25) const;
  // The same with the obstacle map already computed (ObstacleMask()).
  cv::Mat ToMapServerImage(const cv::Mat& obstacle_mask, double free_threshold) const;

 private:
  GridOptions options_;
  cv::Mat log_odds_;   // CV_64F
  cv::Mat observed_;   // CV_8U
};

// Eq. 8: log(p / (1 - p)).
double LogOddsOf(double probability);
double ProbabilityOf(double log_odds);

}  // namespace rovernav::hazard
