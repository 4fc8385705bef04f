#include "hazard/options_json.h"

namespace rovernav::hazard {

using config::Above;
using config::AtLeast;
using config::Between;

void Visit(config::Visitor& v, ChannelOptions& o) {
  v.Flag("enabled", o.enabled, "segment this channel");
  v.Integer("block_size_px", o.block_size_px, "px", AtLeast(3), "Eq. 1 Gaussian neighbourhood (odd)");
  v.Number("t", o.t, "grey level", Between(0, 255), "Eq. 1 threshold t");
  v.Choice("polarity", o.polarity,
           {{Polarity::kDarker, "darker"}, {Polarity::kBrighter, "brighter"}, {Polarity::kBoth, "both"}},
           "which side of mu -/+ t is foreground (rocks and shadows: darker)");
}

void Visit(config::Visitor& v, SegmentationOptions& o) {
  v.Section("intensity", "Eq. 1 on grey cameras", [&] { Visit(v, o.intensity); });
  v.Section("hsv_h", "Eq. 1 on the H channel of colour cameras", [&] { Visit(v, o.hsv[0]); });
  v.Section("hsv_s", "Eq. 1 on the S channel of colour cameras", [&] { Visit(v, o.hsv[1]); });
  v.Section("hsv_v", "Eq. 1 on the V channel of colour cameras", [&] { Visit(v, o.hsv[2]); });
  v.Integer("median_kernel_px", o.median_kernel_px, "px", AtLeast(1), "step 3a median kernel (odd)");
  v.Integer("channel_close_px", o.channel_close_px, "px", AtLeast(0), "step 3b closing diameter (0: skip)");
  v.Integer("channel_open_px", o.channel_open_px, "px", AtLeast(0), "step 3c opening diameter (0: skip)");
  v.Integer("final_open_px", o.final_open_px, "px", AtLeast(0), "step 4 opening diameter (0: skip)");
  v.Integer("final_dilate_px", o.final_dilate_px, "px", AtLeast(0), "step 5 dilation (0: skip)");
  v.Integer("min_box_area_px", o.min_box_area_px, "px^2", AtLeast(1), "smaller boxes are noise");
  v.Number("max_box_fraction", o.max_box_fraction, "", {0, 1, true, false},
           "boxes covering more of the image are ground or shadow");
  v.Integer("ignore_top_rows", o.ignore_top_rows, "px", AtLeast(0), "rows at the top never segmented");
}

void Visit(config::Visitor& v, DetectorOptions::Matching& o) {
  v.Number("min_depth_m", o.min_depth_m, "m", Above(0), "nearest obstacle searched (disparity band)");
  v.Integer("band_margin_px", o.band_margin_px, "px", AtLeast(0), "band rows/columns also searched");
  v.Number("min_ncc", o.min_ncc, "", Between(-1, 1), "Eq. 2: boxes whose best NCC is below this are dropped");
}

void Visit(config::Visitor& v, DetectorOptions::Corners& o) {
  v.Integer("fast_threshold", o.fast_threshold, "grey level", Between(1, 255), "FAST intensity threshold");
  v.Integer("max_corners_per_box", o.max_corners_per_box, "", AtLeast(1), "strongest FAST corners kept per box");
  v.Number("descriptor_size_px", o.descriptor_size_px, "px", Above(0), "keypoint size of the SIFT descriptor");
  v.Number("ratio", o.ratio, "", {0, 1, true, false}, "Lowe's ratio test");
  v.Flag("subpixel_refine", o.subpixel_refine, "refine the right point by a 9x9 NCC parabola (not in the paper)");
  v.Number("max_reprojection_px", o.max_reprojection_px, "px", Above(0), "triangulated points with a larger error are dropped");
}

void Visit(config::Visitor& v, DetectorOptions::Dense& o) {
  v.Flag("enabled", o.enabled, "dense block matching (false: the paper's FAST + SIFT corners, 2.2.2)");
  v.Choice("matcher", o.matcher,
           {{DetectorOptions::Dense::Matcher::kBlockMatching, "bm"}, {DetectorOptions::Dense::Matcher::kSemiGlobal, "sgbm"}},
           "the disparity: cv::StereoBM or cv::StereoSGBM");
  v.Integer("sgbm_block_px", o.sgbm_block_px, "px", Between(1, 11), "StereoSGBM window (odd)");
  v.Number("min_depth_m", o.min_depth_m, "m", Above(0), "nearest point searched");
  v.Number("max_depth_m", o.max_depth_m, "m", Above(0), "farther points are dropped");
  v.Integer("block_px", o.block_px, "px", Between(5, 51), "StereoBM window (odd)");
  v.Integer("uniqueness_percent", o.uniqueness_percent, "%", Between(0, 100), "the matcher's uniqueness ratio");
  v.Integer("texture_threshold", o.texture_threshold, "", AtLeast(0), "windows with less texture get no disparity");
  v.Integer("stride_px", o.stride_px, "px", AtLeast(1), "sample every n-th box pixel ...");
  v.Integer("max_points_per_box", o.max_points_per_box, "", AtLeast(1),
            "... widened so that one box gives at most about this many points");
  v.Flag("whole_image", o.whole_image, "points from every pixel (false: the segmented boxes only)");
  v.Integer("min_points", o.min_points, "", AtLeast(1), "smaller clusters/boxes are dropped ...");
  v.Number("min_points_range_m", o.min_points_range_m, "m", AtLeast(0),
           "... up to this range; beyond, a cluster mostly inside the boxes needs min_points x (range_m / range)^2 "
           "(0: fixed minimum) ...");
  v.Integer("min_points_far", o.min_points_far, "", AtLeast(1), "... but at least this many");
  v.Number("height_quantile", o.height_quantile, "", Between(0, 1), "Eq. 4: max Zw taken as this quantile");
}

void Visit(config::Visitor& v, DetectorOptions::Clusters& o) {
  v.Flag("enabled", o.enabled, "clusters above the local ground (false: the paper's Eq. 4 per box, max Zw - min Zw)");
  v.Number("ground_radius_m", o.ground_radius_m, "m", Above(0), "local-ground neighbourhood radius");
  v.Number("ground_percentile", o.ground_percentile, "", Between(0, 1), "local ground quantile");
  v.Integer("ground_min_points", o.ground_min_points, "", AtLeast(1), "corners: fewer neighbours, the frame's robust plane");
  v.Number("min_elevation_m", o.min_elevation_m, "m", AtLeast(0), "obstacle points are this far above ground");
  v.Number("elevation_noise_px", o.elevation_noise_px, "px", AtLeast(0),
           "dense: disparity error whose vertical effect x elevation_sigmas raises min_elevation_m with range");
  v.Number("elevation_sigmas", o.elevation_sigmas, "", AtLeast(0), "dense: see elevation_noise_px (0: fixed)");
  v.Number("link_m", o.link_m, "m", Above(0), "single-linkage distance (near range)");
  v.Number("link_per_m2", o.link_per_m2, "1/m", AtLeast(0), "the link along the camera's ray grows by this times depth^2");
  v.Number("link_across_px", o.link_across_px, "px", AtLeast(0),
           "dense: link across the ray within link_m plus this many pixels' footprint");
  v.Number("same_box_link_m", o.same_box_link_m, "m", AtLeast(0), "corners: points of one segmented box link up to this distance");
  v.Integer("min_points", o.min_points, "", AtLeast(2), "corners: smaller clusters are dropped (>= candidates.min_points)");
  v.Number("cell_m", o.cell_m, "m", Above(0), "dense: cell side of the local ground and clusters");
}

void Visit(config::Visitor& v, DetectorOptions::Candidates& o) {
  v.Number("outlier_sigmas", o.outlier_sigmas, "", Above(0), "Eq. 3: n of the depth outlier removal");
  v.Integer("min_points", o.min_points, "", AtLeast(2), "candidates with fewer surviving points are dropped");
  v.Number("full_confidence_depth_m", o.full_confidence_depth_m, "m", AtLeast(0), "Eq. 5: c_md = 1 up to this depth ...");
  v.Number("zero_confidence_depth_m", o.zero_confidence_depth_m, "m", Above(0), "... falling linearly to 0 here");
  v.Number("max_depth_std_m", o.max_depth_std_m, "m", Above(0), "Eq. 5: c_std = 1 - sigma_D / this");
}

void Visit(config::Visitor& v, DetectorOptions& o) {
  v.Section("segmentation", "2.1 candidate segmentation", [&] { Visit(v, o.segmentation); });
  v.Section("matching", "2.2.1 NCC box matching (Eq. 2)", [&] { Visit(v, o.matching); });
  v.Section("corners", "2.2.2 FAST + SIFT corner points (dense.enabled false)", [&] { Visit(v, o.corners); });
  v.Section("dense", "dense block-matched points (not in the paper)", [&] { Visit(v, o.dense); });
  v.Section("clusters", "ground-relative clusters (not in the paper)", [&] { Visit(v, o.clusters); });
  v.Section("candidates", "2.2.3 height and confidences (Eqs. 3-5)", [&] { Visit(v, o.candidates); });
}

void Visit(config::Visitor& v, GridOptions& o) {
  v.Number("resolution_m", o.resolution_m, "m", Above(0), "cell side (the paper's 10 cm)");
  v.Number("height_threshold_m", o.height_threshold_m, "m", AtLeast(0), "obstacles taller than this are hazards (Eqs. 10-11)");
  v.Number("height_sigma_m", o.height_sigma_m, "m", AtLeast(0),
           "height error softening Eqs. 10-11 near the threshold (0: the paper's hard switch)");
  v.Number("height_bias_m", o.height_bias_m, "m", Between(-1, 1), "added to each candidate's height: the detector's low bias");
  v.Number("c_nd", o.c_nd, "", Between(0, 0.5), "Eq. 12: p of observed cells without detection");
  v.Number("prior_probability", o.prior_probability, "", {0, 1, true, true}, "p(m_i), the unknown prior");
  v.Number("occupancy_threshold", o.occupancy_threshold, "", {0, 1, true, true}, "obstacle map: cells with p above this ...");
  v.Integer("min_obstacle_cells", o.min_obstacle_cells, "", AtLeast(1),
            "... in 8-connected groups of at least this many cells (1: the paper's map)");
  v.Number("fov_depth_m", o.fov_depth_m, "m", Above(0), "depth of the field-of-view triangle");
  v.Number("min_footprint_radius_m", o.min_footprint_radius_m, "m", AtLeast(0), "a detection covers at least this radius ...");
  v.Number("max_footprint_radius_m", o.max_footprint_radius_m, "m", AtLeast(0), "... and at most this one");
  v.Number("max_abs_log_odds", o.max_abs_log_odds, "", Above(0), "clamp of the cells' log-odds");
}

}  // namespace rovernav::hazard
