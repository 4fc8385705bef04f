// rovernav localize: where the rover is on the orbital tile, and how sure (docs/cli.md).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "commands.h"
#include "core/error.h"
#include "pipeline/localize_stage.h"

namespace rovernav::cli {

Command RegisterLocalizeCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<pipeline::LocalizeRunOptions>();
  CLI::App* app = root.add_subcommand(
      "localize", "Localize the traverse on an orbital tile: landmarks (rovernav roi) matched to the tile's ROIs, Ceres refinement");
  app->add_option("--tile", o->tile_id, "Orbital orthoimage tile id (rovernav info lists them)")->required();
  app->add_option("--traverse", o->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->rig, "Rig of the VO keyframes and rover ROIs")->capture_default_str();
  app->add_option("--prior-sigma-m", o->localize.prior_sigma_m, "Prior position uncertainty (search radius = 2 sigma)")
      ->capture_default_str();
  app->add_option("--prior-sigma-deg", o->localize.prior_sigma_deg, "Prior heading uncertainty (search = 2 sigma)")
      ->capture_default_str();
  app->add_flag("--lost", o->localize.lost, "Ignore the prior: search the whole tile and every heading");
  auto offset_m = std::make_shared<std::vector<double>>();
  app->add_option("--prior-offset-m", *offset_m,
                  "Experiments: shift the prior by E,N metres before the search (the truth is untouched)")
      ->expected(2)
      ->delimiter(',');
  app->add_option("--prior-offset-deg", o->prior_offset_deg,
                  "Experiments: turn the prior by this yaw (degrees, counter-clockwise) about the first keyframe");
  app->add_option("--min-landmark-size-m", o->min_landmark_size_m,
                  "Rover landmarks smaller than this are not used (the tile cannot show them)")
      ->capture_default_str();
  app->add_option("--gate-m", o->localize.gate_m, "Association gate: a landmark ties to a ROI within this distance")
      ->capture_default_str();
  app->add_option("--window-path-m", o->localize.window_path_m,
                  "Association windows hold at least this much traverse (and enough landmarks)")
      ->capture_default_str();
  auto vo_sigma_scale = std::make_shared<std::vector<double>>();
  app->add_option("--vo-sigma-scale", *vo_sigma_scale,
                  "VO's relative-pose sigmas are multiplied by this (one value, or six: wx,wy,wz,vx,vy,vz) before "
                  "they weigh the VO factors; default 1.8,2.0,2.6,4.3,3.6,2.6, measured on simulated traverses")
      ->delimiter(',');
  app->add_option("--seed", o->localize.seed, "Seed of the landmark-pair sampling")->capture_default_str();
  return {app, [o, offset_m, vo_sigma_scale, &global] {
            if (vo_sigma_scale->size() == 1) {
              o->vo_sigma_scale.fill(vo_sigma_scale->front());
            } else if (vo_sigma_scale->size() == 6) {
              std::copy(vo_sigma_scale->begin(), vo_sigma_scale->end(), o->vo_sigma_scale.begin());
            } else if (!vo_sigma_scale->empty()) {
              throw InputError("--vo-sigma-scale takes one value or six (wx,wy,wz,vx,vy,vz), not " +
                               std::to_string(vo_sigma_scale->size()));
            }
            if (offset_m->size() == 2) {
              o->prior_offset_east_m = (*offset_m)[0];
              o->prior_offset_north_m = (*offset_m)[1];
            }
            store::Store store(global.store_path);
            const pipeline::LocalizeRunSummary s = pipeline::RunLocalization(store, *o);
            std::printf("localize run %lld: %s\n", static_cast<long long>(s.run_id), s.decision.c_str());
            std::printf("  %s\n", s.reason.c_str());
            std::printf("  %d keyframes, %d landmarks (%d observations), %d orbital ROIs, %d ties; association %.2f s, "
                        "solve %.2f s\n",
                        s.keyframes, s.landmarks, s.observations, s.rois, s.ties, s.association_s, s.solve_s);
            return 0;  // not_localized is an answer, not a failure
          }};
}

}  // namespace rovernav::cli
