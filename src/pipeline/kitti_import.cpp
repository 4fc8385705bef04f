#include "pipeline/kitti_import.h"

#include "core/sha256.h"
#include "io/kitti_sequence.h"

namespace rovernav::pipeline {

io::TraverseManifest KittiManifest(const std::filesystem::path& sequence_dir, int max_frames) {
  const io::KittiSequence sequence = io::LoadKittiSequence(sequence_dir.string(), max_frames);
  io::TraverseManifest manifest;
  manifest.directory = sequence_dir;
  manifest.manifest_path = sequence_dir / "calib.txt";
  manifest.manifest_sha256 = Sha256HexOfFile(manifest.manifest_path.string());
  const std::string folder = std::filesystem::absolute(sequence_dir).lexically_normal().filename().string();
  manifest.name = folder.rfind("kitti", 0) == 0 ? folder : "kitti-" + folder;
  // Karlsruhe, the KITTI recording area (nominal: the dataset gives no geodetic origin).
  manifest.site = {"Karlsruhe", "Earth", 6378137.0, 298.257223563, 49.0114, 8.4237, 115.0};
  manifest.rover_name = "kitti-car";
  StereoRig rig = sequence.rig;
  rig.name = "locam";
  Eigen::Matrix3d R_body_camera;  // camera x right, y down, z forward -> body x forward, y left, z up
  R_body_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const double camera_height_m = 1.65;
  rig.T_body_left = MakeRigid({0, 0, camera_height_m}, Eigen::Quaterniond(R_body_camera));
  manifest.rigs.push_back(rig);
  manifest.rig_profiles[rig.name] = "kitti";  // datasets/profiles/kitti.json: the VO settings of KITTI's rig
  const Rigid3d T_body_camera = rig.T_body_left;
  for (std::size_t i = 0; i < sequence.left_paths.size(); ++i) {
    io::ManifestFrame frame;
    frame.rig = rig.name;
    frame.sol = 0;
    frame.timestamp_s = 0.1 * static_cast<double>(i);
    frame.left_path = std::filesystem::relative(sequence.left_paths[i], sequence_dir).string();
    frame.right_path = std::filesystem::relative(sequence.right_paths[i], sequence_dir).string();
    if (i < sequence.T_first_left_truth.size()) {
      // T_site_body_i = T_body_camera * T_first_left_i * T_camera_body (site = body frame at frame 0).
      frame.T_site_body_truth = T_body_camera * sequence.T_first_left_truth[i] * T_body_camera.inverse();
    }
    manifest.frames.push_back(frame);
  }
  return manifest;
}

}  // namespace rovernav::pipeline
