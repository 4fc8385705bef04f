// rovernav eval map: stored depth maps against the simulator's truth depth (docs/cli.md).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "pipeline/evaluate.h"

namespace rovernav::cli {

Command RegisterEvalMapCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    rovernav::eval::MapEvalOptions eval;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = SubcommandGroup(root, "eval", "Evaluate a stage against ground truth")
                      ->add_subcommand("map", "Depth-map error against the simulator's truth (000's Figure 6)");
  app->add_option("--truth", o->eval.truth_dir, "The simulator's truth/ folder")->required();
  app->add_option("--traverse", o->eval.traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->eval.rig, "Rig")->capture_default_str();
  app->add_option("--max-range-m", o->eval.max_range_m, "Points up to this depth")->capture_default_str();
  app->add_flag("--json", o->json, "Print one JSON object");
  return {app, [o, &global] {
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const eval::MapEvaluation e = pipeline::EvaluateMapping(store, o->eval);
            if (o->json) {
              nlohmann::json bins = nlohmann::json::array();
              for (double b : e.bins_m) bins.push_back(std::isfinite(b) ? nlohmann::json(b) : nlohmann::json(nullptr));
              const nlohmann::json out = {
                  {"frames", e.frames},
                  {"points", e.points},
                  {"mean_error_m", e.mean_error_m},
                  {"median_error_m", e.median_error_m},
                  {"pct_over_2cm", e.pct_over_2cm},
                  {"mean_signed_error_m", e.mean_signed_error_m},
                  {"p90_error_m", e.p90_error_m},
                  {"completeness", e.completeness},
                  {"completeness_visible", std::isfinite(e.completeness_visible)
                                               ? nlohmann::json(e.completeness_visible)
                                               : nlohmann::json(nullptr)},
                  {"bins", bins}};
              std::printf("%s\n", out.dump().c_str());
              return 0;
            }
            std::printf("frames          %d (%lld points)\n", e.frames, e.points);
            std::printf("mean_error_m    %.4f\nmedian_error_m  %.4f\npct_over_2cm    %.1f\ncompleteness    %.3f\n",
                        e.mean_error_m, e.median_error_m, e.pct_over_2cm, e.completeness);
            std::printf("completeness_visible %.3f\n", e.completeness_visible);
            for (std::size_t b = 0; b < e.bins_m.size(); ++b) {
              std::printf("depth %.1f-%.1f m  %.4f m\n", 0.5 * b, 0.5 * (b + 1), e.bins_m[b]);
            }
            return 0;
          }};
}

}  // namespace rovernav::cli
