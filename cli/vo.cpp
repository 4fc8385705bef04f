// rovernav vo: SPARTAN's stereo visual odometry over the stored frames of one rig (docs/cli.md).
#include <cstdio>

#include "commands.h"
#include "papers.h"
#include "pipeline/stage_config.h"
#include "pipeline/vo_stage.h"
#include "stage_config.h"

namespace rovernav::cli {

Command RegisterVoCommand(CLI::App& root, const GlobalOptions& global) {
  auto options = std::make_shared<pipeline::VoRunOptions>();
  auto config = std::make_shared<ConfigFlags>();
  auto initial = std::make_shared<std::string>("prior");
  CLI::App* app = root.add_subcommand("vo", "Stereo visual odometry over the stored frames (" + kSpartanPaper + ", section 3.2)");
  app->add_option("--traverse", options->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", options->rig, "Rig to run on (default: the traverse's primary rig)");
  app->add_flag("--restart", options->restart, "Drop stored VO results and recompute from the first frame");
  AddSolOption(app, options->sol, "Only this sol's frames (or sols A-B), each sol from the prior pose of its first frame");
  app->add_option("--initial-pose", *initial, "Pose of the first frame: prior, truth or identity")
      ->check(CLI::IsMember({"prior", "truth", "identity"}))
      ->capture_default_str();
  AddConfigFlags(app, *config);
  return {app, [options, config, initial, &global] {
            const auto store = ResolveStageConfig(global.store_path, *config, "vo", options->traverse, options->rig, *options);
            if (config->dump) {
              PrintConfig(config::ToJson(*options));
              return 0;
            }
            options->initial_pose = *initial == "truth"      ? pipeline::InitialPose::kTruth
                                    : *initial == "identity" ? pipeline::InitialPose::kIdentity
                                                             : pipeline::InitialPose::kPrior;
            const pipeline::VoRunSummary summary = pipeline::RunVisualOdometry(*store, *options);
            if (summary.frames_processed == 0) {
              std::printf("vo %s: all %d frames already processed (use --restart to recompute)\n", options->rig.c_str(),
                          summary.frames_total);
            } else {
              std::printf("vo %s: %d frames processed (%d already stored, %d lost) in %.1f s (%.1f frames/s)\n",
                          options->rig.c_str(), summary.frames_processed, summary.frames_already_done,
                          summary.frames_lost, summary.seconds, summary.frames_processed / std::max(1e-9, summary.seconds));
            }
            return 0;
          }};
}

}  // namespace rovernav::cli
