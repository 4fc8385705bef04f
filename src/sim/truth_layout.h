#pragma once
// The simulator's output folder (docs/simulator.md): the names the simulator writes and the
// evaluations (src/eval) and the training on a simulator folder read.
namespace rovernav::sim {

inline constexpr const char* kTraverseDir = "traverse";
inline constexpr const char* kTruthDir = "truth";
inline constexpr const char* kOrbitalDir = "orbital";
// In the truth folder.
inline constexpr const char* kTruthIndex = "truth.json";         // frames, truth poses, depth and label maps
inline constexpr const char* kRocksCsv = "rocks.csv";            // every rock, one row each
inline constexpr const char* kOutcropsJson = "outcrops.json";    // outcrop polygons
inline constexpr const char* kOrthoLabelsTif = "ortho_labels.tif";  // 0 ground, 1 rock, 2 outcrop per ortho pixel

}  // namespace rovernav::sim
