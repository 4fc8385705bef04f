#pragma once
// Simulated scenes shared by the test processes of one ctest run. tests/CMakeLists.txt registers,
// for each name, a FIXTURES_SETUP test `scene_<name>` that runs `rovernav simulate` once into the
// build tree; suites declared with rovernav_test(... SCENES <name>) run after it and only read it.
#include <filesystem>
#include <optional>
#include <string>

#include "common/test_traverse.h"

namespace rovernav::testing {

// The folder of scene `name` when ctest's setup test has completed it (its .sha256 record is written
// last); nullopt otherwise: a gtest binary run by hand, or a ROVERNAV_ONLY build without the CLI.
std::optional<std::filesystem::path> FindSharedScene(const std::string& name);

// Implementation detail of SharedSceneOrSimulate: the note on stderr.
void NoteSceneMissing(const std::string& name, const std::filesystem::path& scratch_scene);

// The shared scene `name`, or else, with a note on stderr naming ctest's setup test,
// `simulate(scratch_scene)`'s scene: the suite simulates its own copy, as the setup test would.
template <typename Simulate>
std::filesystem::path SharedSceneOrSimulate(const std::string& name, const std::filesystem::path& scratch_scene,
                                            Simulate&& simulate) {
  if (auto shared = FindSharedScene(name)) return *shared;
  NoteSceneMissing(name, scratch_scene);
  simulate(scratch_scene);
  return scratch_scene;
}

// The shared scene `name`, or else its setup test's command (tests/CMakeLists.txt) run by `binary`
// into scratch_scene, with the note: the suite simulates its own copy as the setup test would.
// `simulation` is the command's result (exit code 0 and nothing run when the scene is shared).
struct SceneOrSimulation {
  std::filesystem::path dir;
  CommandResult simulation;
};
SceneOrSimulation SharedSceneOrSimulateWith(const std::string& binary, const std::string& name,
                                            const std::filesystem::path& scratch_scene);

}  // namespace rovernav::testing
