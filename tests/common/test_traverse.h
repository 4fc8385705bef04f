#pragma once
// Small traverses written by the tests themselves: random-texture stereo pairs and a manifest.
#include <filesystem>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "io/traverse_manifest.h"

namespace rovernav::testing {

// A fresh, empty scratch directory under the build tree's temp area, removed by the caller.
std::filesystem::path MakeScratchDir(const std::string& name);

struct TestTraverseOptions {
  std::string name = "test-traverse";
  int frames = 4;
  int width = 64;
  int height = 48;
  int sols = 2;          // frames are spread over this many sols
  bool two_rigs = false; // adds a "navcam" rig with the same frames
  unsigned seed = 7;
};

// Writes DIR/traverse.json and DIR/<rig>/NNNN_{L,R}.png; returns the manifest it wrote.
io::TraverseManifest WriteTestTraverse(const std::filesystem::path& dir, const TestTraverseOptions& options = {});

// A fingerprint of every row of every table (for "the store is unchanged" checks).
std::string StoreFingerprint(const std::string& store_path);

// Runs a shell command line; returns the exit code and fills stdout/stderr.
struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
CommandResult RunCommand(const std::string& command_line);

// Starts argv[0] (a path) with argv in a child process, its stdout and stderr in the two files;
// returns the child's pid.
int StartWithOutput(const std::vector<std::string>& argv, const std::filesystem::path& out,
                    const std::filesystem::path& err);

// A command running in the background: `sh -c LINE`, stdout and stderr in DIR/TAG.out and .err.
// Start LINE with `exec` to signal the command itself rather than its shell.
class BackgroundCommand {
 public:
  BackgroundCommand(const std::string& line, const std::filesystem::path& dir, const std::string& tag);
  // exit_code: the exit status, or -N when signal N ended it.
  CommandResult Wait();
  std::string Out() const;
  std::string Err() const;
  int pid() const { return pid_; }

 private:
  int pid_ = -1;
  std::filesystem::path out_, err_;
};
using ::rovernav::ShellQuoted;  // core/file_util.h: text in single quotes for sh
// A file's text; empty when it cannot be read (a child's output file not yet written).
std::string ReadTextOrEmpty(const std::filesystem::path& path);

}  // namespace rovernav::testing
