// rovernav localize: where the rover is on the orbital tile, and how sure (docs/cli.md).
#include <cstdio>
#include <memory>

#include "commands.h"
#include "pipeline/localize_stage.h"
#include "pipeline/stage_config.h"
#include "stage_config.h"

namespace rovernav::cli {

Command RegisterLocalizeCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<pipeline::LocalizeRunOptions>();
  auto config = std::make_shared<ConfigFlags>();
  auto lost = std::make_shared<bool>(false);
  CLI::App* app = root.add_subcommand(
      "localize", "Localize the traverse on an orbital tile: landmarks (rovernav roi) matched to the tile's ROIs, Ceres refinement");
  auto* tile = app->add_option("--tile", o->tile_id, "Orbital orthoimage tile id (rovernav info lists them; required)");
  app->add_option("--traverse", o->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->rig, "Rig of the VO keyframes and rover ROIs (default: the traverse's primary rig)");
  app->add_flag("--lost", *lost, "Ignore the prior: search the whole tile and every heading (the key 'lost')");
  AddConfigFlags(app, *config);
  app->callback([tile, config] {
    if (tile->count() == 0 && !config->dump) throw CLI::RequiredError("--tile");
  });
  return {app, [o, config, lost, &global] {
            const auto store = ResolveStageConfig(global.store_path, *config, "localize", o->traverse, o->rig, *o);
            if (*lost) o->localize.lost = true;
            if (config->dump) {
              PrintConfig(config::ToJson(*o));
              return 0;
            }
            const pipeline::LocalizeRunSummary s = pipeline::RunLocalization(*store, *o);
            std::printf("localize run %lld: %s\n", static_cast<long long>(s.run_id), s.decision.c_str());
            std::printf("  %s\n", s.reason.c_str());
            std::printf("  %d keyframes, %d landmarks (%d observations), %d orbital ROIs, %d ties; association %.2f s, "
                        "solve %.2f s\n",
                        s.keyframes, s.landmarks, s.observations, s.rois, s.ties, s.association_s, s.solve_s);
            if (s.rejected_landmarks > 0) {
              std::printf("  %d landmarks left without a position: none of their observations fits (merged rocks)\n",
                          s.rejected_landmarks);
            }
            return 0;  // not_localized is an answer, not a failure
          }};
}

}  // namespace rovernav::cli
