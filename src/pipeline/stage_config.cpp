#include "pipeline/stage_config.h"

#include "geometry/options_json.h"
#include "hazard/options_json.h"
#include "localize/options_json.h"
#include "roi/options_json.h"
#include "vo/options_json.h"

namespace rovernav::pipeline {

using config::Above;
using config::AtLeast;
using config::Between;

void Visit(config::Visitor& v, VoRunOptions& o) {
  v.Flag("odometry_prior", o.odometry_prior,
         "predict each step by the frames' wheel-odometry/IMU prior poses (false: constant velocity)");
  vo::Visit(v, o.odometry);
}

namespace {

enum class PlaneChoice { kGround, kFronto };
enum class CostChoice { kZncc, kSad };

}  // namespace

void Visit(config::Visitor& v, MapRunOptions& o) {
  PlaneChoice planes = o.ground_parallel ? PlaneChoice::kGround : PlaneChoice::kFronto;
  v.Choice("planes", planes, {{PlaneChoice::kGround, "ground"}, {PlaneChoice::kFronto, "fronto"}},
           "plane family: ground (parallel to the ground from the attitude, the paper's gain) or fronto-parallel");
  o.ground_parallel = planes == PlaneChoice::kGround;
  v.Flag("fit_ground", o.fit_ground,
         "ground planes parallel to the terrain in view, fitted on a coarse sweep (false: the rover's attitude)");
  v.Integer("num_planes", o.num_planes, "", AtLeast(2), "planes swept");
  v.Integer("pyramid_level", o.pyramid_level, "", Between(0, 6), "0 full resolution, 1 half, ...");
  v.Integer("window_px", o.window_px, "px", Between(0, 31),
            "photo-consistency window side (odd; 0: 17 px per 1024 px of image width at the sweep's level, at least 5)");
  CostChoice cost = o.zncc ? CostChoice::kZncc : CostChoice::kSad;
  v.Choice("cost", cost, {{CostChoice::kZncc, "zncc"}, {CostChoice::kSad, "sad"}}, "photo-consistency measure");
  o.zncc = cost == CostChoice::kZncc;
  v.Flag("aggregate", o.aggregate, "semi-global aggregation over the sweep volume (false: the paper's plain winner-take-all)");
  v.Number("refine_step_px", o.refine_step_px, "px", AtLeast(0),
           "sub-plane refinement on the raw ZNCC: image motion per sample (0: parabola on aggregated costs)");
  v.Integer("refine_window_px", o.refine_window_px, "px", Between(0, 31),
            "sub-plane refinement's window side (odd; 0: window_px)");
  v.Flag("refine_reject_at_edge", o.refine_reject_at_edge, "invalidate pixels whose raw optimum is one plane off the winner");
  v.Number("min_refined_zncc", o.min_refined_zncc, "", Between(-1, 1), "refined ZNCC below this: invalid (-1: keep all)");
  v.Number("left_right_max_planes", o.left_right_max_planes, "plane steps", AtLeast(0), "left-right check tolerance");
  v.Number("occlusion_max_planes", o.occlusion_max_planes, "plane steps", AtLeast(0),
           "z-buffer test: a pixel is hidden when its plane is this many behind the nearest landing on its "
           "right pixel");
  v.Integer("speckle_max_px", o.speckle_max_px, "px", AtLeast(0),
            "speckle removal: regions smaller than this many full-resolution pixels (0: off)");
  v.Number("speckle_max_diff_planes", o.speckle_max_diff_planes, "plane steps", AtLeast(0),
           "speckle removal: neighbours within this many planes are one region");
  v.Integer("fill_max_px", o.fill_max_px, "px", Between(0, 10000),
            "hole filling: an invalid pixel takes its neighbours' plane when valid ones lie this near (full-resolution "
            "pixels) along enough directions (0: off)");
  v.Integer("fill_min_directions", o.fill_min_directions, "", Between(1, 8),
            "hole filling: of eight directions, how many must find a valid pixel");
  v.Number("fill_max_spread_planes", o.fill_max_spread_planes, "plane steps", AtLeast(0),
           "hole filling: the neighbours found span at most this many planes");
  v.Number("uniqueness_ratio", o.uniqueness_ratio, "", AtLeast(0), "uniqueness ratio on the aggregated costs (0: off)");
  v.Number("budget_s", o.budget_s, "s", AtLeast(0),
           "time budget per frame: picks pyramid level and planes (anytime; 0: off; also --budget-s)");
  v.Number("min_height_m", o.min_height_m, "m", config::Any(), "ground-parallel sweep: lowest plane above the ground");
  v.Number("max_height_m", o.max_height_m, "m", config::Any(), "ground-parallel sweep: highest plane above the ground (at most 0.9 of the camera's height)");
  v.Number("max_range_m", o.max_range_m, "m", Above(0), "mapped region ahead of the rover");
  v.Number("cell_size_m", o.cell_size_m, "m", Above(0), "elevation map cell size");
  v.Integer("point_stride", o.point_stride, "px", AtLeast(1), "stored points: every n-th pixel");
}

void Visit(config::Visitor& v, HazardRunOptions& o) {
  v.Section("detector", "001 sections 2.1-2.2: the obstacle detector", [&] { hazard::Visit(v, o.detector); });
  v.Section("grid", "001 section 2.3: the occupancy grid", [&] { hazard::Visit(v, o.grid); });
  v.Number("grid_margin_m", o.grid_margin_m, "m", AtLeast(0), "grid: the frames' positions + fov_depth_m + this, all sides");
}

void Visit(config::Visitor& v, OrbitalRoiRunOptions& o) {
  v.Section("detector", "002 section 3.1: orbital blob detection", [&] { roi::Visit(v, o.detector); });
  v.Section("features", "002 section 3.2: ROI features", [&] { roi::Visit(v, o.features); });
  v.Section("train", "002 section 3.2.3: k-NN training (with --train-from)", [&] { roi::Visit(v, o.train); });
  v.Number("sun_azimuth_deg", o.sun_azimuth_deg, "deg", Between(-360, 360),
           "the tile's sun azimuth, clockwise from north (null: the simulator's with --train-from, else the tile's metadata, else the model's)", true);
  v.Flag("use_dem", o.use_dem, "the DEM's relief in the blob features (training and run alike)");
  v.Number("train_skip_small_rocks_below_m", o.train_skip_small_rocks_below_m, "m", AtLeast(0),
           "training: leave out ground blobs over a rock up to this diameter (0: every blob)");
  v.Number("min_rock_vote_share", o.min_rock_vote_share, "", Between(0, 1),
           "a ROI is rock when this share of its k neighbours is rock (0: majority; null: the model's)", true);
  v.Flag("shadow_correction", o.shadow_correction, "rock ROIs moved from their centroid towards the sun by the shadow shift");
  v.Number("sun_elevation_deg", o.sun_elevation_deg, "deg", Between(0, 90),
           "the tile's sun elevation, scaling the shadow correction (null: the tile's metadata, else the training tile's)", true);
}

void Visit(config::Visitor& v, RoverRoiRunOptions& o) {
  v.Section("detector", "002 section 4.1: rover-side ROI detection", [&] { roi::Visit(v, o.detector); });
  v.Number("min_depth_m", o.min_depth_m, "m", Above(0), "nearest stereo depth searched when num_disparities is 0");
  v.Section("features", "002 section 3.2: ROI features", [&] { roi::Visit(v, o.features); });
  v.Section("train", "002 section 4.2: k-NN training (with --train-from)", [&] { roi::Visit(v, o.train); });
  v.Integer("max_training_frames", o.max_training_frames, "", AtLeast(1), "--train-from: frames of the simulated traverse used");
  v.Number("max_depth_m", o.max_depth_m, "m", Above(0), "ROIs placed farther are not merged into landmarks");
  v.Number("min_spacing_m", o.min_spacing_m, "m", AtLeast(0),
           "a frame is processed once the rover moved this far since the last processed one (0: every frame)");
  v.Flag("whole_rocks", o.whole_rocks,
         "a rock ROI takes the centroid and extent of the stereo cluster that holds it (not in the paper)");
  v.Section("whole_rock_detector", "the ground-relative clusters of whole_rocks (001's detector)",
            [&] { hazard::Visit(v, o.whole_rock_detector); });
  v.Number("whole_rock_margin_m", o.whole_rock_margin_m, "m", AtLeast(0), "a ROI belongs to a cluster within its radius + this ...");
  v.Number("whole_rock_min_height_m", o.whole_rock_min_height_m, "m", AtLeast(0), "... standing this high");
  v.Number("whole_rock_face_shift", o.whole_rock_face_shift, "", AtLeast(0),
           "the cluster's centroid moved away from the camera by this share of its radius");
  v.Flag("icp", o.icp, "4.3.1: refine each frame's pose increment by ICP between consecutive stereo clouds");
  v.Section("icp_options", "4.3.1 ICP", [&] { rovernav::Visit(v, o.icp_options); });
  v.Number("icp_max_depth_m", o.icp_max_depth_m, "m", Above(0), "ICP cloud: SGBM points no farther than this ...");
  v.Integer("icp_step_px", o.icp_step_px, "px", AtLeast(1), "... on every n-th row and column");
  v.Number("merge_radius_m", o.merge_radius_m, "m", Above(0), "4.3: same class within max(this, size / 2) is one landmark");
  v.Integer("min_observations", o.min_observations, "", AtLeast(0),
            "a landmark is stored once this many frames saw it (1: the paper; 0: 3 when every frame is processed, else 1)");
  v.Number("disparity_sigma_px", o.disparity_sigma_px, "px", Above(0), "stereo covariance of one observation");
}

void Visit(config::Visitor& v, RoiConfig& o) {
  v.Section("orbital", "rovernav roi --tile (002 section 3)", [&] { Visit(v, o.orbital); });
  v.Section("rover", "rovernav roi --traverse (002 section 4)", [&] { Visit(v, o.rover); });
}

void Visit(config::Visitor& v, LocalizeRunOptions& o) {
  localize::Visit(v, o.localize);
  v.Number("observation_sigma_px", o.observation_sigma_px, "px", Above(0),
           "of a rover ROI's stereo centroid, in u, v and disparity");
  v.Number("gap_sigma_m", o.gap_sigma_m, "m", Above(0), "between keyframes VO did not chain: motion sigma per axis ...");
  v.Number("gap_sigma_deg", o.gap_sigma_deg, "deg", Above(0), "... and rotation sigma");
  v.Number("prior_offset_east_m", o.prior_offset_east_m, "m", config::Any(),
           "experiments: shift the prior east before the search (the truth is untouched)");
  v.Number("prior_offset_north_m", o.prior_offset_north_m, "m", config::Any(), "experiments: ... and north");
  v.Number("prior_offset_deg", o.prior_offset_deg, "deg", Between(-180, 180),
           "experiments: turn the prior by this yaw (counter-clockwise) about the first keyframe");
  v.Number("min_landmark_size_m", o.min_landmark_size_m, "m", AtLeast(0),
           "rover landmarks smaller than this are not used (the tile cannot show them)");
  std::vector<double> scale(o.vo_sigma_scale.begin(), o.vo_sigma_scale.end());
  v.Numbers("vo_sigma_scale", scale, "", Above(0),
            "VO's relative-pose sigmas multiplied by these (wx wy wz vx vy vz) before they weigh the VO factors", 6, 6);
  std::copy(scale.begin(), scale.end(), o.vo_sigma_scale.begin());
}

}  // namespace rovernav::pipeline
