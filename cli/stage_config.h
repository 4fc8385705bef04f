#pragma once
// --config FILE.json and --dump-config, shared by the stage commands (docs/config.md): the file's
// keys are merged over the defaults; --dump-config prints the resolved configuration and exits 0.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "core/config_json.h"
#include "pipeline/profiles.h"
#include "pipeline/sol_range.h"
#include "store/store.h"

namespace rovernav::cli {

struct ConfigFlags {
  std::string path;   // --config
  bool dump = false;  // --dump-config
};

inline void AddConfigFlags(CLI::App* app, ConfigFlags& flags) {
  app->add_option("--config", flags.path, "JSON object of configuration keys merged over the defaults (docs/config.md)");
  app->add_flag("--dump-config", flags.dump, "Print the resolved configuration (JSON) and exit");
}

// The keys of --config over `options`; InputError naming the file and the key.
template <typename T>
void ApplyConfigFile(const ConfigFlags& flags, T& options) {
  if (!flags.path.empty()) config::FromJson(config::ReadJsonFile(flags.path), flags.path, options);
}

// --sol N or --sol A-B (an inclusive range of sols); CLI11 rejects other text, naming the option.
inline void AddSolOption(CLI::App* app, std::optional<pipeline::SolRange>& sol, const std::string& description) {
  app->add_option_function<std::string>(
         "--sol",
         [&sol](const std::string& text) {
           sol = pipeline::ParseSolRange(text);
           if (!sol) throw CLI::ValidationError("--sol", "'" + text + "' is not a sol N or a range A-B (0 <= A <= B)");
         },
         description)
      ->type_name("N|A-B");
}

inline void PrintConfig(const nlohmann::json& resolved) { std::printf("%s\n", resolved.dump(2).c_str()); }

// A stage's configuration, resolved in three layers: the built-in defaults, the `section` of the
// rig's sensor profile (pipeline/profiles.h), then --config. `rig` (empty: the traverse's primary
// rig, the one rig rule) becomes the resolved name. Returns the store; for --dump-config it is
// opened read-only, and without a store file or traverse the profile layer is empty.
template <typename T>
std::unique_ptr<store::Store> ResolveStageConfig(const std::string& store_path, const ConfigFlags& flags,
                                                 const std::string& section, const std::string& traverse,
                                                 std::string& rig, T& options) {
  // The file is checked first, so that its errors come before those of the store.
  nlohmann::json file;
  if (!flags.path.empty()) {
    file = config::ReadJsonFile(flags.path);
    T checked = options;
    config::FromJson(file, flags.path, checked);
  }
  std::unique_ptr<store::Store> store;
  if (!flags.dump) {
    store = std::make_unique<store::Store>(store_path);
  } else if (store::StoreExists(store_path)) {
    store = std::make_unique<store::Store>(store_path, store::OpenMode::kReadOnly);
  }
  if (store && !(flags.dump && store->ListTraverses().empty())) {
    const pipeline::StageRig resolved = pipeline::ResolveStageRig(*store, traverse, rig);
    rig = resolved.rig;
    pipeline::ApplyProfile(resolved, section, options);
    if (!flags.dump && !resolved.profile.empty())
      std::printf("rig %s: sensor profile '%s' (datasets/profiles/%s.json, as ingested) under the configuration\n",
                  rig.c_str(), resolved.profile.c_str(), resolved.profile.c_str());
  }
  if (!flags.path.empty()) config::FromJson(file, flags.path, options);
  return store;
}

}  // namespace rovernav::cli
