// rovernav map: space-sweep dense stereo over the stored frames of one rig (docs/cli.md).
#include <cstdio>

#include "commands.h"
#include "pipeline/map_stage.h"

namespace rovernav::cli {

Command RegisterMapCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<pipeline::MapRunOptions>();
  auto family = std::make_shared<std::string>("ground");
  auto cost = std::make_shared<std::string>("zncc");
  auto pose = std::make_shared<std::string>("auto");
  auto no_aggregation = std::make_shared<bool>(false);
  CLI::App* app = root.add_subcommand("map", "Space-sweep dense stereo (000_a9c6031ef00979ae.txt 3.1): depth, points, elevation map");
  app->add_option("--traverse", o->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->rig, "Rig")->capture_default_str();
  app->add_option("--frames", o->frame_indices, "Positions in the rig's frame list (default: all)");
  app->add_flag("--restart", o->restart, "Drop stored map rows of these frames and recompute");
  app->add_option("--planes", *family, "Plane family: ground (parallel to the ground from the attitude) or fronto")
      ->check(CLI::IsMember({"ground", "fronto"}))
      ->capture_default_str();
  app->add_option("--num-planes", o->num_planes, "Planes swept")->capture_default_str();
  app->add_option("--pyramid-level", o->pyramid_level, "0 full resolution, 1 half, ...")->capture_default_str();
  app->add_option("--window", o->window_px, "Photo-consistency window side (odd), pixels")->capture_default_str();
  app->add_option("--cost", *cost, "zncc or sad")->check(CLI::IsMember({"zncc", "sad"}))->capture_default_str();
  app->add_flag("--no-aggregation", *no_aggregation, "Plain winner-take-all, as the paper's FPGA sweep");
  app->add_option("--refine-step-px", o->refine_step_px,
                  "Sub-plane refinement on the raw ZNCC: image motion per sample, px (0: parabola on aggregated costs)")
      ->capture_default_str();
  app->add_option("--refine-reject-edge", o->refine_reject_at_edge, "Invalidate pixels whose raw optimum is 1 plane off the winner")
      ->capture_default_str();
  app->add_option("--min-zncc", o->min_refined_zncc, "Refined ZNCC below this: invalid (-1: keep all)")->capture_default_str();
  app->add_option("--lr-max-planes", o->left_right_max_planes, "Left-right check tolerance, plane steps")->capture_default_str();
  app->add_option("--speckle-px", o->speckle_max_px, "Speckle removal: regions smaller than this, px (0: off)")
      ->capture_default_str();
  app->add_option("--speckle-max-diff-planes", o->speckle_max_diff_planes,
                  "Speckle removal: neighbours within this many planes are one region")
      ->capture_default_str();
  app->add_option("--uniqueness", o->uniqueness_ratio, "Uniqueness ratio on the aggregated costs (0: off)")
      ->capture_default_str();
  app->add_option("--budget-s", o->budget_s, "Time budget per frame: picks pyramid level and planes (anytime)");
  app->add_option("--cell-size-m", o->cell_size_m, "Elevation map cell size")->capture_default_str();
  app->add_option("--pose", *pose, "Pose placing the points: auto (VO, else prior, else truth), vo, prior, truth")
      ->check(CLI::IsMember({"auto", "vo", "prior", "truth"}))
      ->capture_default_str();
  return {app, [o, family, cost, pose, no_aggregation, &global] {
            o->ground_parallel = *family == "ground";
            o->zncc = *cost == "zncc";
            o->aggregate = !*no_aggregation;
            o->pose_source = pipeline::ParsePoseSource(*pose);
            store::Store store(global.store_path);
            const pipeline::MapRunSummary s = pipeline::RunMapping(store, *o);
            std::printf("map %s: %d frames processed (%d already stored) in %.1f s, %.0f %% of pixels with depth\n",
                        o->rig.c_str(), s.frames_processed, s.frames_already_done, s.seconds, 100 * s.mean_valid_fraction);
            return 0;
          }};
}

}  // namespace rovernav::cli
