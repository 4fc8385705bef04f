// rovernav eval vo: stored VO poses against the ground truth (docs/cli.md).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "pipeline/evaluate.h"

namespace rovernav::cli {
namespace {

// A segment length as a JSON key: 3 significant digits, so that the 10/20/50 % segments of a short
// traverse (0.2, 0.4, 1 m on 2 m) keep distinct, correct keys; whole metres from 100 m up.
std::string SegmentKey(double length_m) {
  char key[32];
  std::snprintf(key, sizeof key, length_m >= 100 ? "%.0f" : "%.3g", length_m);
  return key;
}

}  // namespace

Command RegisterEvalVoCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    rovernav::eval::VoEvalOptions eval;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = SubcommandGroup(root, "eval", "Evaluate a stage against ground truth")
                      ->add_subcommand("vo", "VO trajectory error against the ground-truth poses, and a top-view plot");
  app->add_option("--traverse", o->eval.traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->eval.rig, "Rig")->capture_default_str();
  app->add_option("--plot", o->eval.plot_path, "Top-view figure (.png or .svg) of truth, VO and wheel odometry");
  app->add_flag("--json", o->json, "Print one JSON object");
  return {app, [o, &global] {
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const eval::VoEvaluation e = pipeline::EvaluateVisualOdometry(store, o->eval);
            if (o->json) {
              nlohmann::json segments = nlohmann::json::object();
              for (const auto& s : e.segments) segments[SegmentKey(s.length_m)] = s.error_pct;
              nlohmann::json out = {{"frames", e.frames},
                                    {"distance_m", e.distance_m},
                                    {"final_error_m", e.final_error_m},
                                    {"final_error_pct", e.final_error_pct},
                                    {"max_error_m", e.max_error_m},
                                    {"rot_error_deg_per_m", e.rot_error_deg_per_m},
                                    {"segment_error_pct", segments}};
              if (e.wheel_final_error_m >= 0) out["wheel_final_error_m"] = e.wheel_final_error_m;
              std::printf("%s\n", out.dump().c_str());
              return 0;
            }
            std::printf("frames               %d\n", e.frames);
            std::printf("distance_m           %.3f\n", e.distance_m);
            std::printf("final_error_m        %.3f (%.2f %%)\n", e.final_error_m, e.final_error_pct);
            std::printf("max_error_m          %.3f\n", e.max_error_m);
            std::printf("rot_error_deg_per_m  %.4f\n", e.rot_error_deg_per_m);
            for (const auto& s : e.segments) {
              std::printf("segment %6s m      %.2f %% (%d segments)\n", SegmentKey(s.length_m).c_str(),
                          s.error_pct, s.segments);
            }
            if (e.wheel_final_error_m >= 0) std::printf("wheel odometry final %.3f m\n", e.wheel_final_error_m);
            return 0;
          }};
}

}  // namespace rovernav::cli
