// rovernav eval roi: stored ROIs and landmarks against the simulator's truth (docs/cli.md; the
// matching rule is in src/eval/roi_eval.h and docs/accuracy.md).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "eval_output.h"
#include "pipeline/evaluate.h"

namespace rovernav::cli {
namespace {

nlohmann::json ConfusionJson(const eval::Confusion& c) {
  nlohmann::json rows = nlohmann::json::object();
  const char* names[3] = {"ground", "rock", "outcrop"};
  for (int t = 0; t < 3; ++t)
    for (int p = 0; p < 3; ++p) rows[names[t]][names[p]] = c[static_cast<std::size_t>(t)][static_cast<std::size_t>(p)];
  return rows;
}

void PrintConfusion(const char* title, const eval::Confusion& c) {
  std::printf("%s confusion [truth \\ predicted]   ground     rock  outcrop\n", title);
  const char* names[3] = {"ground", "rock", "outcrop"};
  for (int t = 0; t < 3; ++t)
    std::printf("  %-34s %8d %8d %8d\n", names[t], c[static_cast<std::size_t>(t)][0], c[static_cast<std::size_t>(t)][1],
                c[static_cast<std::size_t>(t)][2]);
}

nlohmann::json OrNull(double v) { return v < 0 ? nlohmann::json(nullptr) : nlohmann::json(v); }

}  // namespace

Command RegisterEvalRoiCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    rovernav::eval::RoiEvalOptions eval;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = SubcommandGroup(root, "eval", "Evaluate a stage against ground truth")
                      ->add_subcommand("roi", "ROIs and landmarks against the simulator's truth (002 sections 3-4)");
  app->add_option("--truth", o->eval.truth_dir, "The simulator's truth/ folder")->required();
  app->add_option("--tile", o->eval.tile_id, "Orbital tile (default: the only one with ROIs)");
  app->add_option("--traverse", o->eval.traverse, "Traverse (default: the store's only traverse)");
  app->add_option("--min-rock-m", o->eval.min_rock_diameter_m, "Orbital rocks counted for recall")->capture_default_str();
  app->add_option("--range-m", o->eval.landmark_range_m, "Rover side: within this distance of the rover")->capture_default_str();
  app->add_flag("--json", o->json, "Print one JSON object");
  return {app, [o, &global] {
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const eval::RoiEvaluation e = pipeline::EvaluateRoi(store, o->eval);
            if (o->json) {
              nlohmann::json out = nlohmann::json::object();
              if (e.has_orbital) {
                out["orbital.tile_id"] = e.tile_id;
                out["orbital.rois"] = e.orbital_rois;
                out["orbital.truth_rocks"] = e.truth_rocks;
                out["orbital.truth_outcrops"] = e.truth_outcrops;
                out["orbital.false_detections"] = e.false_detections;
                out["orbital.rock.recall"] = e.orbital_rock_recall;
                out["orbital.rock.precision"] = e.orbital_rock_precision;
                out["orbital.outcrop.recall"] = e.orbital_outcrop_recall;
                out["orbital.outcrop.precision"] = e.orbital_outcrop_precision;
                out["orbital.ground_rejected"] = e.orbital_ground_rejected;
                out["orbital.rock.detected"] = e.orbital_rock_detected;
                out["orbital.rock.precision_strict"] = e.orbital_rock_precision_strict;
                out["orbital.ground_rejected_strict"] = e.orbital_ground_rejected_strict;
                out["orbital.rock.precision_by_coverage"] = e.orbital_rock_precision_by_coverage;
                out["orbital.ground_rejected_by_coverage"] = e.orbital_ground_rejected_by_coverage;
                out["orbital.small_rock_rois"] = {{"ground", e.orbital_small_rock_rois[0]},
                                                  {"rock", e.orbital_small_rock_rois[1]},
                                                  {"outcrop", e.orbital_small_rock_rois[2]}};
                out["orbital.rock.recall_by_diameter_m"] = RecallBinsJson(e.orbital_rock_recall_by_diameter);
                out["orbital.confusion"] = ConfusionJson(e.orbital_confusion);
              }
              out["loo_accuracy.orbital"] = OrNull(e.loo_accuracy_orbital);
              if (e.has_rover) {
                out["rover.landmarks"] = e.rover_landmarks;
                out["rover.truth_rocks"] = e.rover_truth_rocks;
                out["rover.rock.recall"] = e.rover_rock_recall;
                out["rover.rock.precision"] = e.rover_rock_precision;
                out["landmarks.position_error_m"] = OrNull(e.landmarks_position_error_m);
                out["landmarks.matched"] = e.landmarks_matched;
                out["rover.confusion"] = ConfusionJson(e.rover_confusion);
              }
              out["loo_accuracy.rover"] = OrNull(e.loo_accuracy_rover);
              std::printf("%s\n", out.dump().c_str());
              return 0;
            }
            if (e.has_orbital) {
              std::printf("orbital tile %lld: %d ROIs, %d truth rocks >= %.2f m, %d truth outcrops, %d false detections\n",
                          static_cast<long long>(e.tile_id), e.orbital_rois, e.truth_rocks, o->eval.min_rock_diameter_m,
                          e.truth_outcrops, e.false_detections);
              std::printf("orbital.rock.recall         %.3f\norbital.rock.precision      %.3f\n", e.orbital_rock_recall,
                          e.orbital_rock_precision);
              std::printf("orbital.rock.detected       %.3f (any class)\n", e.orbital_rock_detected);
              PrintRecallBins("orbital.rock.recall", e.orbital_rock_recall_by_diameter);
              std::printf("orbital.rock.precision_strict %.3f, orbital.ground_rejected_strict %.3f (ROIs over rocks < %.2f m "
                          "as false detections)\n",
                          e.orbital_rock_precision_strict, e.orbital_ground_rejected_strict, o->eval.min_rock_diameter_m);
              std::printf("orbital.rock.precision_by_coverage %.3f, orbital.ground_rejected_by_coverage %.3f (truth class "
                          "from the label coverage alone)\n",
                          e.orbital_rock_precision_by_coverage, e.orbital_ground_rejected_by_coverage);
              std::printf("orbital.small_rock_rois     %d (classified ground %d, rock %d, outcrop %d; don't-care)\n",
                          e.orbital_small_rock_rois[0] + e.orbital_small_rock_rois[1] + e.orbital_small_rock_rois[2],
                          e.orbital_small_rock_rois[0], e.orbital_small_rock_rois[1], e.orbital_small_rock_rois[2]);
              std::printf("orbital.outcrop.recall      %.3f\norbital.outcrop.precision   %.3f\n", e.orbital_outcrop_recall,
                          e.orbital_outcrop_precision);
              std::printf("orbital.ground_rejected     %.3f\nloo_accuracy.orbital        %.3f\n", e.orbital_ground_rejected,
                          e.loo_accuracy_orbital);
              PrintConfusion("orbital", e.orbital_confusion);
            }
            if (e.has_rover) {
              std::printf("rover: %d landmarks, %d truth rocks in range\n", e.rover_landmarks, e.rover_truth_rocks);
              std::printf("rover.rock.recall           %.3f\nrover.rock.precision        %.3f\n", e.rover_rock_recall,
                          e.rover_rock_precision);
              std::printf("landmarks.position_error_m  %.3f (%d matched)\nloo_accuracy.rover          %.3f\n",
                          e.landmarks_position_error_m, e.landmarks_matched, e.loo_accuracy_rover);
              PrintConfusion("rover", e.rover_confusion);
            }
            return 0;
          }};
}

}  // namespace rovernav::cli
