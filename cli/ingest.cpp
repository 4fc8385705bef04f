// rovernav ingest PATH...: a traverse downlink, a KITTI sequence or mission products into the
// store (docs/cli.md).
#include <cstdio>

#include "commands.h"
#include "core/error.h"
#include "pipeline/ingest.h"
#include "pipeline/kitti_import.h"
#include "pipeline/pds_ingest.h"
#include "stage_config.h"

namespace rovernav::cli {
namespace {

int RunPdsIngest(const std::vector<std::string>& paths, const std::string& traverse, bool show_progress,
                 const GlobalOptions& global) {
  std::vector<std::filesystem::path> inputs(paths.begin(), paths.end());
  pipeline::PdsIngestOptions options;
  options.traverse_name = traverse;
  options.show_progress = show_progress;
  // Every product is read and checked before the store is opened, so bad input never creates one.
  const pipeline::MissionIngestPlan plan = pipeline::PlanMissionIngest(inputs, options);
  store::Store store(global.store_path);
  const pipeline::PdsIngestSummary summary = pipeline::IngestMissionProducts(store, plan);
  // A folder of crops or licences would fill the screen: the first few, then a count.
  constexpr std::size_t kNoticesShown = 3;
  for (std::size_t i = 0; i < summary.notices.size() && i < kNoticesShown; ++i) {
    std::fprintf(stderr, "notice: %s\n", summary.notices[i].c_str());
  }
  if (summary.notices.size() > kNoticesShown) {
    std::fprintf(stderr, "notice: ... and %zu more files skipped or noted\n", summary.notices.size() - kNoticesShown);
  }
  std::string traverses;
  for (const std::string& name : summary.traverses) {
    if (!traverses.empty()) traverses += ", ";
    traverses += name;
  }
  std::printf("%d products into %s (traverse %s): %d stereo and %d mono frames added, %d already stored\n",
              summary.products, store::StoreDisplayName(global.store_path).c_str(), traverses.c_str(), summary.stereo_frames_added,
              summary.mono_frames_added, summary.frames_already_stored);
  for (const auto& [type, count] : summary.products_per_model_type) std::printf("  %s: %d\n", type.c_str(), count);
  return 0;
}

}  // namespace

Command RegisterIngestCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    std::vector<std::string> paths;
    pipeline::IngestOptions ingest;
    std::string format = "traverse";
    std::string traverse;
    int max_frames = -1;
  };
  auto options = std::make_shared<Options>();
  CLI::App* app = root.add_subcommand("ingest", "Ingest a traverse directory (traverse.json + images) into the store");
  app->add_option("PATH", options->paths,
                  "Directory holding traverse.json (--format traverse, kitti), or product files and directories "
                  "(--format pds)")
      ->required();
  app->add_option("--batch-frames", options->ingest.batch_frames, "Frames committed per transaction")
      ->capture_default_str();
  app->add_option("--format", options->format,
                  "traverse (traverse.json), kitti (a KITTI odometry sequence) or pds (PDS3, PDS4, VICAR, raw-image JSON)")
      ->check(CLI::IsMember({"traverse", "kitti", "pds"}))
      ->capture_default_str();
  app->add_option("--max-frames", options->max_frames, "With --format kitti: import only the first N frames");
  app->add_option("--traverse", options->traverse, "With --format pds: the traverse name (default pds-<mission>)");
  AddSolOption(app, options->ingest.sol, "Only the manifest's frames on this sol (or sols A-B)");
  return {app, [options, &global] {
            if (options->ingest.sol && options->format != "traverse")
              throw InputError("ingest --sol takes a traverse directory (--format traverse), not --format " +
                               options->format);
            if (options->format == "pds") {
              return RunPdsIngest(options->paths, options->traverse, options->ingest.show_progress, global);
            }
            if (options->paths.size() != 1) {
              throw InputError("ingest --format " + options->format + " takes one directory, not " +
                               std::to_string(options->paths.size()) + " paths");
            }
            const std::string& traverse_dir = options->paths.front();
            // Read and check the input before the store is opened, so bad input never creates one.
            const io::TraverseManifest manifest = options->format == "kitti"
                                                      ? pipeline::KittiManifest(traverse_dir, options->max_frames)
                                                      : io::ReadTraverseManifest(traverse_dir);
            store::Store store(global.store_path);
            const pipeline::IngestSummary summary = pipeline::IngestManifest(store, manifest, options->ingest);
            if (summary.frames_added == 0) {
              std::printf("traverse %s: already in %s, nothing added (%d frames)\n", summary.traverse_name.c_str(),
                          store::StoreDisplayName(global.store_path).c_str(), summary.frames_already_stored);
            } else {
              std::printf("traverse %s: %d frames added to %s (%d already stored, %d in manifest%s)\n",
                          summary.traverse_name.c_str(), summary.frames_added, store::StoreDisplayName(global.store_path).c_str(),
                          summary.frames_already_stored, summary.frames_in_manifest,
                          options->ingest.sol ? (" on " + options->ingest.sol->Describe()).c_str() : "");
            }
            return 0;
          }};
}

}  // namespace rovernav::cli
