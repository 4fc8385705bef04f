#pragma once
// --config FILE.json and --dump-config, shared by the stage commands (docs/config.md): the file's
// keys are merged over the defaults; --dump-config prints the resolved configuration and exits 0.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "core/config_json.h"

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

inline void PrintConfig(const nlohmann::json& resolved) { std::printf("%s\n", resolved.dump(2).c_str()); }

}  // namespace rovernav::cli
