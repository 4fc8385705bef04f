#include "common/shared_scene.h"

#include <algorithm>
#include <cstdio>

namespace rovernav::testing {

namespace fs = std::filesystem;

std::optional<fs::path> FindSharedScene(const std::string& name) {
  const fs::path dir = fs::path(ROVERNAV_TEST_SCENES) / name;
  // tests/common/scene.cmake writes the record after the simulation has finished.
  if (!fs::is_regular_file(fs::path(dir.string() + ".sha256")) || !fs::is_directory(dir)) return std::nullopt;
  return dir;
}

void NoteSceneMissing(const std::string& name, const fs::path& scratch_scene) {
  std::fprintf(stderr,
               "note: shared scene %s/%s is missing (ctest's setup test scene_%s writes it: "
               "ctest -R '^scene_%s$'); simulating a private copy into %s\n",
               ROVERNAV_TEST_SCENES, name.c_str(), name.c_str(), name.c_str(), scratch_scene.string().c_str());
}

SceneOrSimulation SharedSceneOrSimulateWith(const std::string& binary, const std::string& name,
                                            const fs::path& scratch_scene) {
  SceneOrSimulation out;
  out.simulation.exit_code = 0;
  out.dir = SharedSceneOrSimulate(name, scratch_scene, [&](const fs::path& dir) {
    std::string command;
    const std::string all = ROVERNAV_TEST_SCENE_COMMANDS;  // name=command|name=command...
    for (std::size_t at = 0; at <= all.size();) {
      const std::size_t end = std::min(all.find('|', at), all.size());
      const std::string entry = all.substr(at, end - at);
      if (entry.rfind(name + "=", 0) == 0) command = entry.substr(name.size() + 1);
      at = end + 1;
    }
    if (command.empty()) {
      out.simulation = {1, "", "no scene " + name + " in tests/CMakeLists.txt"};
      return;
    }
    out.simulation = RunCommand(binary + " " + command + " --out '" + dir.string() + "'");
  });
  return out;
}

}  // namespace rovernav::testing
