// rovernav eval rock-masks: rover-side rock ROIs on real single images against their rock masks
// (marsdata-v2; docs/cli.md, the matching rule in src/pipeline/rock_mask_eval.h).
#include <cstdio>
#include <optional>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "pipeline/rock_mask_eval.h"

namespace rovernav::cli {
namespace {

nlohmann::json ScoreJson(const eval::RockMaskScore& s) {
  const auto or_null = [](bool defined, double share) { return defined ? nlohmann::json(share) : nlohmann::json(nullptr); };
  return {{"pixel_iou", s.Iou()},
          {"outline_iou", s.OutlineIou()},
          {"outline_px", s.outline_px},
          {"rocks_outlined", s.rocks_outlined},
          {"outlined_recall", or_null(s.truth_rocks > 0, s.OutlinedRecall())},
          {"outlines", s.outlines},
          {"outline_precision", or_null(s.outlines > 0, s.OutlinePrecision())},
          {"predicted_px", s.predicted_px},
          {"truth_px", s.truth_px},
          {"truth_rocks", s.truth_rocks},
          {"rock_recall", or_null(s.truth_rocks > 0, s.Recall())},
          {"rock_detected", or_null(s.truth_rocks > 0, s.Detected())},
          {"rock_rois", s.rock_rois},
          {"rock_precision", or_null(s.rock_rois > 0, s.Precision())},
          {"rois", s.rois}};
}

}  // namespace

Command RegisterEvalRockMasksCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    pipeline::RockMaskEvalOptions eval;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = SubcommandGroup(root, "eval", "Evaluate a stage against ground truth")
                      ->add_subcommand("rock-masks", "Rover rock ROIs on single real images against rock masks (img_N.png + mask_N.png)");
  app->add_option("--images", o->eval.images_dir, "Folder of img_N.png and mask_N.png (rock = yellow)")->required();
  app->add_option("--model", o->eval.model, "Rover ROI model in the store")->capture_default_str();
  app->add_flag("--leave-one-image-out", o->eval.leave_one_image_out,
                "Classify each image with a model trained on the other images' masks (no store needed)");
  app->add_option("--overlay-dir", o->eval.overlay_dir, "Write rocks_N.png: rock ROIs red, mask outlines yellow");
  app->add_option("--min-rock-area-px", o->eval.min_rock_area_px, "Mask components smaller than this are not rocks")
      ->capture_default_str();
  app->add_option("--hessian-sigmas-px", o->eval.detector.blobs.hessian_sigmas_px,
                  "Hessian scales of the detector (4.1.1), pixels")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--entropy-window-px", o->eval.detector.blobs.entropy_window_px, "Entropy neighbourhood (odd), pixels")
      ->capture_default_str();
  app->add_option("--min-blob-area-px", o->eval.detector.blobs.min_blob_area_px, "Smaller blobs are dropped")
      ->capture_default_str();
  app->add_option("--outline-grow", o->eval.outline.grow,
                  "Rock outlines: GrabCut's window is each group of rock ROIs grown by this share of its size per side")
      ->capture_default_str();
  app->add_option("--outline-min-grow-px", o->eval.outline.min_grow_px, "Rock outlines: ... and by at least this many pixels")
      ->capture_default_str();
  app->add_option("--outline-merge-px", o->eval.outline.merge_px,
                  "Rock outlines: rock ROIs within this many pixels share one window")
      ->capture_default_str();
  app->add_flag("--json", o->json, "Print one JSON object");
  return {app, [o, &global] {
            std::optional<store::Store> store;
            if (!o->eval.leave_one_image_out) store.emplace(global.store_path, store::OpenMode::kReadOnly);
            const pipeline::RockMaskEvaluation e = pipeline::EvaluateRockMasks(store ? &*store : nullptr, o->eval);
            if (o->json) {
              nlohmann::json out = ScoreJson(e.total);
              out["mean_pixel_iou"] = e.mean_iou;
              out["mean_outline_iou"] = e.mean_outline_iou;
              out["model"] = {{"name", e.model_name}, {"feature_set", e.feature_set}, {"k", e.k},
                              {"training_samples", e.training_samples}};
              out["seconds"] = e.seconds;
              for (const auto& r : e.images) out["images"][r.name] = ScoreJson(r.score);
              std::printf("%s\n", out.dump().c_str());
              return 0;
            }
            std::printf("model '%s': features %s, k = %d, %d training samples%s\n", e.model_name.c_str(), e.feature_set.c_str(),
                        e.k, e.training_samples, o->eval.leave_one_image_out ? " per held-out image" : "");
            std::printf("%-8s %9s %8s %10s %10s %9s %6s %11s %9s %9s\n", "image", "pixel_iou", "rocks", "recall",
                        "detected", "precision", "rois", "outline_iou", "outlined", "outline_p");
            auto row = [](const std::string& name, const eval::RockMaskScore& s) {
              std::printf("%-8s %9.3f %8d %10.3f %10.3f %9.3f %6d %11.3f %9.3f %9.3f\n", name.c_str(), s.Iou(), s.truth_rocks,
                          s.Recall(), s.Detected(), s.Precision(), s.rois, s.OutlineIou(), s.OutlinedRecall(),
                          s.OutlinePrecision());
            };
            for (const auto& r : e.images) row(r.name, r.score);
            row("pooled", e.total);
            std::printf("mean pixel IoU %.3f (outlines %.3f) over %zu images in %.1f s\n", e.mean_iou, e.mean_outline_iou,
                        e.images.size(), e.seconds);
            return 0;
          }};
}

}  // namespace rovernav::cli
