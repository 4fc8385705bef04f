#pragma once
// Real-image rock-mask layout (marsdata-v2: img_N.png next to a yellow mask_N.png) made from a
// simulated scene, for the eval rock-masks tests.
#include <filesystem>
#include <vector>

namespace rovernav::testing {

// Writes the first `count` labelled left frames of simulator folder scene_dir that show at least
// min_rock_px rock pixels as out_dir/img_N.png and mask_N.png (N = 1, 2, ...); returns the rock
// pixel count of each frame written. Throws std::runtime_error on an unreadable frame or label.
std::vector<int> WriteRockMaskPairs(const std::filesystem::path& scene_dir, const std::filesystem::path& out_dir,
                                    int count, int min_rock_px = 200);

}  // namespace rovernav::testing
