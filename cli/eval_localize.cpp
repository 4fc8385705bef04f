// rovernav eval localize: a localization run against the ground-truth poses (docs/cli.md).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "pipeline/evaluate.h"

namespace rovernav::cli {

Command RegisterEvalLocalizeCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    rovernav::eval::LocalizeEvalOptions eval;
    std::int64_t run_id = 0;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = SubcommandGroup(root, "eval", "Evaluate a stage against ground truth")
                      ->add_subcommand("localize", "Localized keyframes against the truth, VO alone for comparison, a top-view plot");
  app->add_option("--traverse", o->eval.traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--run", o->run_id, "Localization run id (default: the latest)");
  app->add_option("--plot", o->eval.plot_path, "Top-view figure (.png or .svg) over the orthoimage: truth, VO only, localized with 3-sigma ellipses");
  app->add_flag("--json", o->json, "Print one JSON object");
  return {app, [o, &global] {
            if (o->run_id > 0) o->eval.run_id = o->run_id;
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const eval::LocalizeEvaluation e = pipeline::EvaluateLocalization(store, o->eval);
            auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
            if (o->json) {
              nlohmann::json out = {{"run_id", e.run_id},
                                    {"decision", e.decision},
                                    {"reason", e.reason},
                                    {"keyframes", e.keyframes},
                                    {"rms_error_m", number(e.rms_error_m)},
                                    {"max_error_m", number(e.max_error_m)},
                                    {"final_error_m", number(e.final_error_m)},
                                    {"vo_only_rms_error_m", number(e.vo_only_rms_error_m)},
                                    {"vo_only_final_error_m", number(e.vo_only_final_error_m)},
                                    {"ties", e.ties},
                                    {"solve_s", e.solve_s}};
              if (!o->eval.plot_path.empty()) out["plot"] = {{"path", o->eval.plot_path}, {"note", e.plot_note}};
              std::printf("%s\n", out.dump().c_str());
              return 0;
            }
            std::printf("run                    %lld\n", static_cast<long long>(e.run_id));
            std::printf("decision               %s (%s)\n", e.decision.c_str(), e.reason.c_str());
            std::printf("keyframes              %d\n", e.keyframes);
            std::printf("rms_error_m            %.3f\n", e.rms_error_m);
            std::printf("max_error_m            %.3f\n", e.max_error_m);
            std::printf("final_error_m          %.3f\n", e.final_error_m);
            std::printf("vo_only_rms_error_m    %.3f\n", e.vo_only_rms_error_m);
            std::printf("vo_only_final_error_m  %.3f\n", e.vo_only_final_error_m);
            std::printf("ties                   %d\n", e.ties);
            std::printf("solve_s                %.2f\n", e.solve_s);
            if (!o->eval.plot_path.empty()) std::printf("plot                   %s, %s\n", o->eval.plot_path.c_str(), e.plot_note.c_str());
            return 0;
          }};
}

}  // namespace rovernav::cli
