// rovernav info: what the store holds (docs/cli.md).
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "core/error.h"
#include "pipeline/info.h"
#include "pipeline/provenance.h"
#include "store/writer_lock.h"

namespace rovernav::cli {

Command RegisterInfoCommand(CLI::App& root, const GlobalOptions& global) {
  CLI::App* app = root.add_subcommand("info", "Summarise the store: sites, traverses, sols, frames per rig, tiles");
  return {app, [&global] {
            if (!store::StoreExists(global.store_path)) {
              throw InputError(global.store_path + ": no such store");
            }
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            std::fputs(pipeline::FormatStoreSummary(pipeline::SummarizeStore(store)).c_str(), stdout);
            std::fputs(pipeline::FormatStageRuns(store).c_str(), stdout);
            // A run in progress shows its committed frames only (docs/store.md, "Concurrent runs").
            if (const auto writer = store::CurrentWriter(global.store_path)) {
              std::printf("being written by %s (its frames appear as they are committed)\n", writer->c_str());
            }
            return 0;
          }};
}

}  // namespace rovernav::cli
