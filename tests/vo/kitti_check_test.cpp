// Real data: KITTI odometry 06, frames 0-50 (issue 4 target: final_error_pct <= 1.0; libviso2
// VISO2-S gets 1.06 % on these frames). Skips when ../shared/data is absent.
#include "vo/kitti_check.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

namespace rovernav::vo {
namespace {

TEST(KittiCheckTest, Sequence06Frames0To50) {
  const std::string dir = std::string(ROVERNAV_SHARED_DATA) + "/kitti-odometry-06";
  if (!std::filesystem::exists(dir + "/calib.txt")) GTEST_SKIP() << "no KITTI data at " << dir;
  const io::KittiSequence sequence = io::LoadKittiSequence(dir, 51);
  ASSERT_EQ(sequence.left_paths.size(), 51u);
  ASSERT_EQ(sequence.T_first_left_truth.size(), 51u);
  EXPECT_NEAR(sequence.rig.BaselineM(), 0.537, 1e-3);
  const KittiCheck check = RunKittiCheck(sequence, KittiOptions());
  std::printf("KITTI 06 frames 0-%d: distance %.2f m, final error %.3f m = %.2f %%, max %.3f m, final rotation "
              "error %.3f deg, min inliers %d, lost %d, %.1f ms/frame\n",
              check.frames - 1, check.distance_m, check.final_error_m, check.final_error_pct, check.max_error_m,
              check.final_rotation_error_deg, check.min_inliers, check.lost_frames, check.mean_ms_per_frame);
  EXPECT_EQ(check.lost_frames, 0);
  EXPECT_NEAR(check.distance_m, 59.9, 0.5);
  EXPECT_LE(check.final_error_pct, 1.0);
}

}  // namespace
}  // namespace rovernav::vo
