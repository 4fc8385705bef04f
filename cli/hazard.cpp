// rovernav hazard: stereo obstacle detection and the occupancy grid over stored frames (docs/cli.md).
#include <cstdio>

#include "commands.h"
#include "pipeline/hazard_stage.h"

namespace rovernav::cli {

Command RegisterHazardCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<pipeline::HazardRunOptions>();
  auto pose = std::make_shared<std::string>("auto");
  CLI::App* app = root.add_subcommand(
      "hazard", "Stereo obstacle detection and Bayesian occupancy grid (001_e93c7ad28761889e.txt section 2)");
  app->add_option("--traverse", o->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->rig, "Rig")->capture_default_str();
  app->add_option("--frames", o->frame_indices, "Positions in the rig's frame list, increasing (default: all)");
  app->add_flag("--restart", o->restart, "Drop stored hazard rows of these frames and recompute");
  app->add_option("--pose", *pose, "Pose placing the detections: auto (VO, else prior, else truth), vo, prior, truth")
      ->check(CLI::IsMember({"auto", "vo", "prior", "truth"}))
      ->capture_default_str();
  app->add_option("--height-threshold-m", o->grid.height_threshold_m, "Obstacles taller than this are hazards")
      ->capture_default_str();
  app->add_option("--height-sigma-m", o->grid.height_sigma_m,
                  "Height error softening Eqs. 10-11 near the threshold (0: the paper's hard switch)")
      ->capture_default_str();
  app->add_option("--height-bias-m", o->grid.height_bias_m,
                  "Added to each candidate's height before Eqs. 10-11: the detector's low bias (0: as measured)")
      ->capture_default_str();
  app->add_option("--occupancy-threshold", o->grid.occupancy_threshold, "Obstacle map: cells with p above this")
      ->capture_default_str();
  app->add_option("--min-obstacle-cells", o->grid.min_obstacle_cells,
                  "Obstacle map: ... in 8-connected groups of at least this many cells (1: the paper's map)")
      ->capture_default_str();
  app->add_option("--c-nd", o->grid.c_nd, "Eq. 12: p of observed cells without detection, in [0, 0.5]")
      ->capture_default_str();
  app->add_option("--truth-depth", o->truth_depth_dir,
                  "Diagnostics: the simulator's truth/ folder; its depth maps replace stereo (the detector's ceiling)");
  app->add_option("--fov-depth-m", o->grid.fov_depth_m, "Depth of the field-of-view triangle")->capture_default_str();
  app->add_option("--resolution-m", o->grid.resolution_m, "Grid cell side")->capture_default_str();
  app->add_option("--min-ncc", o->detector.min_ncc, "Eq. 2: boxes whose best NCC is below this are dropped")
      ->capture_default_str();
  app->add_option("--fast-threshold", o->detector.fast_threshold, "FAST intensity threshold")->capture_default_str();
  app->add_option("--threshold-t", o->detector.segmentation.intensity.t,
                  "Eq. 1 threshold t (grey cameras; the V channel of colour ones follows it)")
      ->capture_default_str();
  app->add_option("--block-size-px", o->detector.segmentation.intensity.block_size_px,
                  "Eq. 1 Gaussian neighbourhood (odd; the V channel of colour cameras follows it)")
      ->capture_default_str();
  app->add_option("--min-box-area-px", o->detector.segmentation.min_box_area_px, "Smaller boxes are noise")
      ->capture_default_str();
  app->add_option("--median-px", o->detector.segmentation.median_kernel_px, "Step 3a median kernel (odd)")
      ->capture_default_str();
  app->add_option("--dilate-px", o->detector.segmentation.final_dilate_px, "Step 5 dilation (0 = skip)")
      ->capture_default_str();
  app->add_flag("!--box-height", o->detector.ground_relative_clusters,
               "The paper's Eq. 4 per box (max Zw - min Zw) instead of ground-relative clusters");
  app->add_option("--min-elevation-m", o->detector.min_elevation_m, "Clusters: obstacle points are this far above ground")
      ->capture_default_str();
  app->add_option("--ground-radius-m", o->detector.ground_radius_m, "Clusters: local-ground neighbourhood radius")
      ->capture_default_str();
  app->add_option("--cluster-link-m", o->detector.cluster_link_m, "Clusters: single-linkage distance (near range)")
      ->capture_default_str();
  app->add_option("--cluster-link-per-m2", o->detector.cluster_link_per_m2,
                  "Dense clusters: the link along the camera's ray grows by this times depth^2 (stereo depth error)")
      ->capture_default_str();
  app->add_option("--cluster-link-across-px", o->detector.cluster_link_across_px,
                  "Dense clusters: link across the camera's ray within --cluster-link-m plus this many pixels")
      ->capture_default_str();
  app->add_option("--max-corners-per-box", o->detector.max_corners_per_box, "Strongest FAST corners kept per box")
      ->capture_default_str();
  app->add_option("--min-cluster-points", o->detector.min_cluster_points, "Clusters: smaller ones are dropped")
      ->capture_default_str();
  app->add_flag("!--sparse", o->detector.dense_disparity,
               "The paper's FAST + SIFT corners (2.2.2) instead of the dense disparity inside the boxes; with "
               "--box-height the paper's whole path (also set --min-cluster-points/--max-corners-per-box as wanted)");
  app->add_option("--dense-max-depth-m", o->detector.dense_max_depth_m, "Dense: farther points are dropped")
      ->capture_default_str();
  app->add_option("--elevation-noise-px", o->detector.elevation_noise_px,
                  "Dense: disparity error whose vertical effect, x --elevation-sigmas, raises --min-elevation-m with range")
      ->capture_default_str();
  app->add_option("--elevation-sigmas", o->detector.elevation_sigmas, "Dense: see --elevation-noise-px (0: fixed)")
      ->capture_default_str();
  app->add_option("--dense-block-px", o->detector.dense_block_px, "Dense: block-matching window (odd)")
      ->capture_default_str();
  app->add_option("--dense-uniqueness", o->detector.dense_uniqueness_percent, "Dense: uniqueness ratio (%)")
      ->capture_default_str();
  app->add_option("--dense-texture-threshold", o->detector.dense_texture_threshold,
                  "Dense: windows with less texture get no disparity")
      ->capture_default_str();
  app->add_option("--dense-stride-px", o->detector.dense_stride_px, "Dense: sample every n-th box pixel")
      ->capture_default_str();
  app->add_option("--dense-max-points-per-box", o->detector.dense_max_points_per_box,
                  "Dense: the stride widens so one box gives at most about this many points")
      ->capture_default_str();
  app->add_option("--dense-min-points", o->detector.dense_min_points, "Dense: smaller clusters/boxes are dropped")
      ->capture_default_str();
  app->add_option("--dense-min-points-range-m", o->detector.dense_min_points_range_m,
                  "Dense: beyond this range a cluster mostly inside the segmented boxes needs only "
                  "--dense-min-points x (range_m / range)^2 points (0: fixed minimum)")
      ->capture_default_str();
  app->add_option("--dense-min-points-far", o->detector.dense_min_points_far,
                  "Dense: ... but at least this many")
      ->capture_default_str();
  app->add_option("--dense-cell-m", o->detector.dense_cell_m, "Dense: cell side of the local ground and clusters")
      ->capture_default_str();
  app->add_option("--height-quantile", o->detector.height_quantile, "Dense: Eq. 4's max Zw as this quantile")
      ->capture_default_str();
  app->add_flag("!--dense-boxes-only", o->detector.dense_whole_image,
               "Dense: points from the segmented boxes only (default: every pixel)");
  app->add_option("--ground-percentile", o->detector.ground_percentile, "Clusters: local ground quantile")
      ->capture_default_str();
  return {app, [o, pose, &global] {
            o->pose_source = pipeline::ParsePoseSource(*pose);
            o->detector.segmentation.hsv[2].t = o->detector.segmentation.intensity.t;
            o->detector.segmentation.hsv[2].block_size_px = o->detector.segmentation.intensity.block_size_px;
            store::Store store(global.store_path);
            const pipeline::HazardRunSummary s = pipeline::RunHazardDetection(store, *o);
            std::printf(
                "hazard %s: %d frames processed (%d already stored) in %.1f s (%.3f s per frame), %d candidates, "
                "%d obstacle cells, depths from %s\n",
                o->rig.c_str(), s.frames_processed, s.frames_already_done, s.seconds, s.mean_frame_seconds,
                s.candidates, s.obstacle_cells, pipeline::DescribeDepthSource(s.depth_source).c_str());
            return 0;
          }};
}

}  // namespace rovernav::cli
