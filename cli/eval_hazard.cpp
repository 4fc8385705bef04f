// rovernav eval hazard: the stored obstacle map against the simulator's rocks (docs/cli.md).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "eval_output.h"
#include "pipeline/evaluate.h"
#include "pipeline/hazard_stage.h"

namespace rovernav::cli {

Command RegisterEvalHazardCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    rovernav::eval::HazardEvalOptions eval;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = SubcommandGroup(root, "eval", "Evaluate a stage against ground truth")
                      ->add_subcommand("hazard", "Object-wise obstacle detection against the simulator's rocks (001's f1.5)");
  app->add_option("--truth", o->eval.truth_dir, "The simulator's truth/ folder")->required();
  app->add_option("--traverse", o->eval.traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->eval.rig, "Rig")->capture_default_str();
  app->add_option("--height-threshold-m", o->eval.height_threshold_m, "Truth rocks taller than this (default: the run's)");
  app->add_option("--match-tolerance-m", o->eval.match_tolerance_m, "Hit: within rock radius + this")->capture_default_str();
  app->add_option("--dont-care-m", o->eval.dont_care_m,
                  "Obstacles are rocks at least the threshold plus this tall; shorter rocks above the threshold count neither way")
      ->capture_default_str();
  app->add_flag("--json", o->json, "Print one JSON object");
  return {app, [o, &global] {
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const eval::HazardEvaluation e = pipeline::EvaluateHazard(store, o->eval);
            if (o->json) {
              nlohmann::json misses = nlohmann::json::array();
              for (const auto& m : e.misses) {
                misses.push_back({{"rock_id", m.rock_id}, {"x_m", m.x_m}, {"y_m", m.y_m}, {"height_m", m.height_m},
                                  {"closest_m", m.closest_m}});
              }
              nlohmann::json false_positive_list = nlohmann::json::array();
              for (const auto& f : e.false_positive_obstacles) {
                false_positive_list.push_back(
                    {{"x_m", f.x_m}, {"y_m", f.y_m}, {"cells", f.cells},
                     {"nearest_rock_m", std::isfinite(f.nearest_rock_m) ? nlohmann::json(f.nearest_rock_m) : nlohmann::json(nullptr)},
                     {"nearest_rock_height_m", f.nearest_rock_height_m}});
              }
              auto counts = [](const eval::HazardObjectScore& score) {
                return nlohmann::json{{"tp", score.tp}, {"fp", score.fp}, {"fn", score.fn}, {"dont_care", score.dont_care},
                                      {"precision", score.precision}, {"recall", score.recall},
                                      {"missed_within_5m", score.missed_within_5m}};
              };
              const nlohmann::json out = {{"f1_5", e.object.f_beta},
                                          {"f1_5_counts", counts(e.object)},
                                          {"dont_care_m", e.dont_care_m},
                                          {"f1_5_strict", e.strict.f_beta},
                                          {"f1_5_strict_counts", counts(e.strict)},
                                          {"frames", e.frames},
                                          {"depth_source", e.depth_source},
                                          {"height_threshold_m", e.height_threshold_m},
                                          {"truth_rocks", e.truth_rocks},
                                          {"detected_rocks", e.detected_rocks},
                                          {"obstacles", e.obstacles},
                                          {"correct_obstacles", e.correct_obstacles},
                                          {"false_positives", e.false_positives},
                                          {"false_positives_on_small_rocks", e.false_positives_on_small_rocks},
                                          {"precision", e.object.precision},
                                          {"recall", e.object.recall},
                                          {"missed_within_5m", e.object.missed_within_5m},
                                          {"recall_by_height_m", RecallBinsJson(e.recall_by_height)},
                                          {"range_m", e.range_m},
                                          {"height_error_m", e.height_error_m},
                                          {"height_samples", e.height_samples},
                                          {"misses", misses},
                                          {"false_positive_obstacles", false_positive_list}};
              std::printf("%s\n", out.dump().c_str());
              return 0;
            }
            std::printf("frames             %d\nheight_threshold_m %.3f\n", e.frames, e.height_threshold_m);
            std::printf("depth_source       %s\n", pipeline::DescribeDepthSource(e.depth_source).c_str());
            std::printf("truth_rocks        %d (detected %d)\nobstacles          %d (correct %d)\n", e.truth_rocks,
                        e.detected_rocks, e.obstacles, e.correct_obstacles);
            std::printf("false_positives    %d (%d on rocks below the threshold)\n", e.false_positives,
                        e.false_positives_on_small_rocks);
            std::printf("f1_5               %.3f (tp %d, fp %d, fn %d, %d don't-care rocks %.2f-%.2f m)\n",
                        e.object.f_beta, e.object.tp, e.object.fp, e.object.fn, e.object.dont_care, e.height_threshold_m,
                        e.height_threshold_m + e.dont_care_m);
            std::printf("precision          %.3f\nrecall             %.3f\n", e.object.precision, e.object.recall);
            std::printf("f1_5_strict        %.3f (tp %d, fp %d, fn %d; precision %.3f over objects, recall %.3f)\n",
                        e.strict.f_beta, e.strict.tp, e.strict.fp, e.strict.fn, e.strict.precision, e.strict.recall);
            PrintRecallBins("recall of rocks", e.recall_by_height);
            std::printf("missed_within_5m   %d (strict %d)\nrange_m            %.2f\nheight_error_m     %.3f (%d detections)\n",
                        e.object.missed_within_5m, e.strict.missed_within_5m, e.range_m, e.height_error_m, e.height_samples);
            for (const auto& m : e.misses) {
              std::printf("missed rock %lld at (%.2f, %.2f), %.2f m high, closest %.1f m\n", m.rock_id, m.x_m, m.y_m,
                          m.height_m, m.closest_m);
            }
            for (const auto& f : e.false_positive_obstacles) {
              std::printf("false obstacle at (%.2f, %.2f), %d cells, nearest rock %.2f m off and %.2f m high\n", f.x_m,
                          f.y_m, f.cells, f.nearest_rock_m, f.nearest_rock_height_m);
            }
            return 0;
          }};
}

}  // namespace rovernav::cli
