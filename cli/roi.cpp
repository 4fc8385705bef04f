// rovernav roi: regions of interest on an orbital tile (002 section 3) or along a traverse
// (section 4), classified by a stored k-NN model (docs/cli.md).
#include <cmath>
#include <cstdio>

#include "commands.h"
#include "core/error.h"
#include "papers.h"
#include "pipeline/roi_stage.h"
#include "pipeline/stage_config.h"
#include "stage_config.h"

namespace rovernav::cli {

namespace {

void PrintModel(const pipeline::RoiModelSummary& m, const char* side) {
  if (m.origin == "shipped")
    std::printf("notice: the store has no %s model '%s': using the simulator-trained one rovernav ships "
                "(datasets/models/%s.json); --train-from or --model-store give your own\n",
                side, m.name.c_str(), side);
  std::printf("model '%s' (%s, id %lld): features %s, k = %d, leave-one-out accuracy %.3f over %d samples\n",
              m.name.c_str(), m.origin.c_str(), static_cast<long long>(m.model_id), m.feature_set.c_str(), m.k,
              m.loo_accuracy, m.training_samples);
}

}  // namespace

Command RegisterRoiCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    std::int64_t tile_id = -1;
    std::string traverse;
    pipeline::RoiModelChoice model;
    std::vector<std::string> train_from;  // the first trains; more (orbital) join its training set
    bool restart = false;
    std::string overlay;
    std::string rig;  // empty: the traverse's primary rig
    std::string pose = "auto";
    pipeline::RoiConfig config;
  };
  auto o = std::make_shared<Options>();
  auto config = std::make_shared<ConfigFlags>();
  CLI::App* app = root.add_subcommand("roi", "Regions of interest on an orbital tile or a traverse (" + kRoiPaper + ")");
  // At most one of --tile and --traverse, checked by the parser; without either (and without
  // --dump-config) bad usage, exit 2, as with both.
  CLI::Option_group* target = app->add_option_group("target", "What to detect on: one of --tile, --traverse");
  auto* tile = target->add_option("--tile", o->tile_id, "Orbital image tile id (rovernav info lists them)");
  auto* traverse = target->add_option("--traverse", o->traverse, "Traverse name: rover-side ROIs and landmarks");
  target->require_option(0, 1);
  app->add_option("--model", o->model.name, "ROI model name in the store (one per side)")->capture_default_str();
  app->add_option("--train-from", o->train_from,
                  "Simulator output folder: train the model on its labels and store it (orbital: more folders join "
                  "the first one's training set)");
  app->add_option("--model-store", o->model.model_store, "Another store to copy the --model from");
  app->add_flag("--restart", o->restart, "Drop stored ROIs of the tile/traverse and detect again");
  app->add_option("--overlay", o->overlay, "PNG of the ROIs over the tile (or the first frame's left image)");
  app->add_option("--rig", o->rig, "Rig of the rover-side ROIs (default: the traverse's primary rig)");
  app->add_option("--pose", o->pose, "Poses placing rover ROIs: auto (VO, else prior, else truth), vo, prior, truth")
      ->check(CLI::IsMember({"auto", "vo", "prior", "truth"}))
      ->capture_default_str();
  AddConfigFlags(app, *config);
  app->callback([tile, traverse, config] {
    if (tile->count() + traverse->count() == 0 && !config->dump)
      throw CLI::RequiredError("roi: one of --tile, --traverse");
  });
  return {app, [o, config, &global, tile] {
            // Orbital ROIs have no rig, so no sensor profile: defaults, then --config.
            std::unique_ptr<store::Store> store_owner;
            if (tile->count() > 0) {
              ApplyConfigFile(*config, o->config);
              if (!config->dump) store_owner = std::make_unique<store::Store>(global.store_path);
            } else {
              if (o->train_from.size() > 1)
                throw InputError("--train-from: one folder for --traverse (several pool orbital training tiles, --tile)");
              store_owner = ResolveStageConfig(global.store_path, *config, "roi", o->traverse, o->rig, o->config);
            }
            if (config->dump) {
              PrintConfig(config::ToJson(o->config));
              return 0;
            }
            if (!o->train_from.empty()) o->model.train_from = o->train_from.front();
            store::Store& store = *store_owner;
            if (tile->count() > 0) {
              pipeline::OrbitalRoiRunOptions run = o->config.orbital;
              run.tile_id = o->tile_id;
              run.model = o->model;
              run.restart = o->restart;
              run.overlay_png = o->overlay;
              if (o->train_from.size() > 1) run.train_also_from.assign(o->train_from.begin() + 1, o->train_from.end());
              const pipeline::OrbitalRoiRunSummary s = pipeline::RunOrbitalRoi(store, run);
              PrintModel(s.model, "orbital");
              for (const std::string& m : s.detector_mismatches)
                std::fprintf(stderr, "rovernav roi: warning: detector setting %s; its blobs may not be what the model learnt\n",
                             m.c_str());
              std::printf("tile %lld: %d ROIs%s (%d rock, %d outcrop, %d ground) detected in %.2f s, %.1f s in all\n",
                          static_cast<long long>(o->tile_id), s.rois, s.already_done ? " already stored" : "",
                          s.per_class[1], s.per_class[2], s.per_class[0], s.detect_seconds, s.seconds);
              if (!s.already_done)
                std::printf("blob DEM relief: %s\n", s.dem_relief ? "yes" : "no (no DEM linked, or use_dem false)");
              if (!s.already_done && s.rock_vote_share_source == "majority")
                std::printf("rock vote share: majority (none given or recorded with the model)\n");
              else if (!s.already_done)
                std::printf("rock vote share: %g (%s)\n", s.rock_vote_share,
                            s.rock_vote_share_source == "model" ? "recorded with the model" : "given");
              if (s.localization_runs_dropped > 0)
                std::printf("dropped %d localization run(s) of this tile: they tied to the replaced ROIs\n",
                            s.localization_runs_dropped);
              if (std::isfinite(s.shadow_shift_per_diameter))
                std::printf("rock ground positions: centroids moved %.3f blob diameters towards the sun (shadow correction)\n",
                            s.shadow_shift_per_diameter);
              else if (!s.already_done)
                std::printf("rock ground positions: none (no shadow correction: shadow_correction false, no sun azimuth, "
                            "or a model trained without one)\n");
              if (std::isfinite(s.shading_azimuth_deg))
                std::printf("blob shading features: sun azimuth %.1f deg (%s)\n", s.shading_azimuth_deg,
                            s.sun_source.c_str());
              return 0;
            }
            pipeline::RoverRoiRunOptions run = o->config.rover;
            run.traverse = o->traverse;
            run.rig = o->rig;
            run.model = o->model;
            run.restart = o->restart;
            run.overlay_png = o->overlay;
            run.pose_source = pipeline::ParsePoseSource(o->pose);
            const pipeline::RoverRoiRunSummary s = pipeline::RunRoverRoi(store, run);
            PrintModel(s.model, "rover");
            std::printf("traverse %s, rig %s: %d frames (%d skipped by min_spacing_m), %d ROIs%s (%d rock, %d outcrop, %d ground; %d with depth), "
                        "%d landmarks (%d seen in fewer than %d frames not stored; poses: %s) in %.1f s\n",
                        o->traverse.c_str(), o->rig.c_str(), s.frames, s.frames_skipped, s.rois, s.already_done ? " already stored" : "",
                        s.per_class[1], s.per_class[2], s.per_class[0], s.rois_placed, s.landmarks,
                        s.landmarks_unconfirmed, s.min_observations_used, s.pose_source.c_str(), s.seconds);
            if (!o->overlay.empty() && !s.overlay_written)
              std::fprintf(stderr, "rovernav roi: warning: %s not written: no frame of the traverse has stored ROIs\n",
                           o->overlay.c_str());
            if (run.icp)
              std::printf("ICP: %d frame increments refined (mean correction %.3f m), %d kept as the pose source gave them\n",
                          s.icp_refined, s.icp_mean_correction_m, s.icp_failed);
            if (s.localization_runs_dropped > 0)
              std::printf("dropped %d localization run(s) of this traverse: they used the replaced landmarks\n",
                          s.localization_runs_dropped);
            return 0;
          }};
}

}  // namespace rovernav::cli
