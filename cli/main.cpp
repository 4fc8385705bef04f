// rovernav: the ground-segment localization tool. Exit codes: 0 success, 1 bad input or
// failure (one line on stderr), 2 bad usage.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "commands.h"
#include "core/error.h"
#include "core/version.h"

int main(int argc, char** argv) {
  using namespace rovernav::cli;
  CLI::App root{"rovernav: offline ground-segment localization for planetary rovers"};
  root.set_version_flag("--version", std::string("rovernav ") + rovernav::kVersion);
  root.require_subcommand(1);
  root.fallthrough();
  GlobalOptions global;
  root.add_option("--store", global.store_path, "Store: a SQLite file (default rovernav.sqlite) or a postgresql:// URL");

  std::vector<Command> commands;
  for (CommandFactory factory : kCommandFactories) commands.push_back(factory(root, global));

  try {
    root.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return root.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    root.exit(e);
    return 2;
  }
  for (Command& command : commands) {
    if (!command.app->parsed()) continue;
    const std::string name = CommandPath(command.app);
    try {
      return command.run();
    } catch (const rovernav::Error& e) {
      std::fprintf(stderr, "rovernav %s: %s\n", name.c_str(), rovernav::OneLine(e.what()).c_str());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rovernav %s: internal error: %s\n", name.c_str(), rovernav::OneLine(e.what()).c_str());
      return 1;
    }
  }
  return 2;
}
