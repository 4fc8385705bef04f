// rovernav map: space-sweep dense stereo over the stored frames of one rig (docs/cli.md).
#include <cstdio>

#include "commands.h"
#include "papers.h"
#include "pipeline/map_stage.h"
#include "pipeline/stage_config.h"
#include "stage_config.h"

namespace rovernav::cli {

Command RegisterMapCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<pipeline::MapRunOptions>();
  auto config = std::make_shared<ConfigFlags>();
  auto pose = std::make_shared<std::string>("auto");
  CLI::App* app = root.add_subcommand("map", "Space-sweep dense stereo: depth, points, elevation map (" + kSpartanPaper + ", section 3.1)");
  app->add_option("--traverse", o->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->rig, "Rig (default: the traverse's primary rig)");
  app->add_option("--frames", o->frame_indices, "Positions in the rig's frame list (default: all)");
  AddSolOption(app, o->sol, "Only the frames on this sol (or sols A-B)");
  app->add_flag("--restart", o->restart, "Drop stored map rows of these frames and recompute");
  auto* budget = app->add_option("--budget-s", o->budget_s, "Time budget per frame: picks pyramid level and planes (anytime)");
  app->add_option("--pose", *pose, "Pose placing the points: auto (VO, else prior, else truth), vo, prior, truth")
      ->check(CLI::IsMember({"auto", "vo", "prior", "truth"}))
      ->capture_default_str();
  AddConfigFlags(app, *config);
  return {app, [o, config, pose, budget, &global] {
            const double budget_s = o->budget_s;
            const auto store = ResolveStageConfig(global.store_path, *config, "map", o->traverse, o->rig, *o);
            if (budget->count() > 0) o->budget_s = budget_s;  // the flag over the file
            if (config->dump) {
              PrintConfig(config::ToJson(*o));
              return 0;
            }
            o->pose_source = pipeline::ParsePoseSource(*pose);
            const pipeline::MapRunSummary s = pipeline::RunMapping(*store, *o);
            std::printf("map %s: %d frames processed (%d already stored) in %.1f s, %.0f %% of pixels with depth\n",
                        o->rig.c_str(), s.frames_processed, s.frames_already_done, s.seconds, 100 * s.mean_valid_fraction);
            return 0;
          }};
}

}  // namespace rovernav::cli
