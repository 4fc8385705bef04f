// rovernav hazard: stereo obstacle detection and the occupancy grid over stored frames (docs/cli.md).
#include <cstdio>

#include "commands.h"
#include "papers.h"
#include "pipeline/hazard_stage.h"
#include "pipeline/stage_config.h"
#include "stage_config.h"

namespace rovernav::cli {

Command RegisterHazardCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<pipeline::HazardRunOptions>();
  auto config = std::make_shared<ConfigFlags>();
  auto pose = std::make_shared<std::string>("auto");
  CLI::App* app = root.add_subcommand(
      "hazard", "Stereo obstacle detection and Bayesian occupancy grid (" + kObstaclePaper + ", section 2)");
  app->add_option("--traverse", o->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->rig, "Rig (default: the traverse's primary rig)");
  app->add_option("--frames", o->frame_indices, "Positions in the rig's frame list, increasing (default: all)");
  app->add_flag("--restart", o->restart, "Drop stored hazard rows of these frames and recompute");
  app->add_option("--pose", *pose, "Pose placing the detections: auto (VO, else prior, else truth), vo, prior, truth")
      ->check(CLI::IsMember({"auto", "vo", "prior", "truth"}))
      ->capture_default_str();
  app->add_option("--truth-depth", o->truth_depth_dir,
                  "Diagnostics: the simulator's truth/ folder; its depth maps replace stereo (the detector's ceiling)");
  AddConfigFlags(app, *config);
  return {app, [o, config, pose, &global] {
            const auto store = ResolveStageConfig(global.store_path, *config, "hazard", o->traverse, o->rig, *o);
            if (config->dump) {
              PrintConfig(config::ToJson(*o));
              return 0;
            }
            o->pose_source = pipeline::ParsePoseSource(*pose);
            const pipeline::HazardRunSummary s = pipeline::RunHazardDetection(*store, *o);
            std::printf(
                "hazard %s: %d frames processed (%d already stored) in %.1f s (%.3f s per frame), %d candidates, "
                "%d obstacle cells, depths from %s\n",
                o->rig.c_str(), s.frames_processed, s.frames_already_done, s.seconds, s.mean_frame_seconds,
                s.candidates, s.obstacle_cells, pipeline::DescribeDepthSource(s.depth_source).c_str());
            return 0;
          }};
}

}  // namespace rovernav::cli
