#include "common/cahvor_traverse.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/file_util.h"
#include "io/traverse_manifest.h"

namespace rovernav::testing {

namespace fs = std::filesystem;
using nlohmann::json;

CahvModel CahvorOfPinhole(const PinholeIntrinsics& k, const Eigen::Vector3d& R) {
  CahvModel m;
  m.type = CahvModelType::kCahvor;
  m.width = k.width;
  m.height = k.height;
  m.C = Eigen::Vector3d::Zero();
  m.A = Eigen::Vector3d::UnitZ();
  m.H = k.fx * Eigen::Vector3d::UnitX() + k.cx * m.A;  // Yakimovsky & Cunningham: H = hs H' + hc A
  m.V = k.fy * Eigen::Vector3d::UnitY() + k.cy * m.A;
  m.O = m.A;
  m.R = R;
  return m;
}

CahvorEyes CahvorEyesOf(const StereoRig& rig, const Eigen::Vector3d& R) {
  const Rigid3d T_body_right = rig.T_body_left * rig.T_right_left.inverse();
  return {TransformCahvModel(CahvorOfPinhole(rig.left, R), rig.T_body_left),
          TransformCahvModel(CahvorOfPinhole(rig.right, R), T_body_right)};
}

namespace {

// Maps from each CAHVOR pixel to the pinhole pixel its ray meets (both in the camera frame).
void PinholeMaps(const PinholeIntrinsics& k, const Eigen::Vector3d& R, cv::Mat* map_x, cv::Mat* map_y) {
  const CahvCamera cahvor(CahvorOfPinhole(k, R));
  const PinholeCamera pinhole(k);
  *map_x = cv::Mat(k.height, k.width, CV_32FC1);
  *map_y = cv::Mat(k.height, k.width, CV_32FC1);
  for (int y = 0; y < k.height; ++y) {
    for (int x = 0; x < k.width; ++x) {
      const auto pixel = pinhole.Project(cahvor.Unproject(Eigen::Vector2d(x, y)));
      map_x->at<float>(y, x) = pixel ? static_cast<float>(pixel->x()) : -1.0f;
      map_y->at<float>(y, x) = pixel ? static_cast<float>(pixel->y()) : -1.0f;
    }
  }
}

void Warp(const fs::path& from, const fs::path& to, const cv::Mat& map_x, const cv::Mat& map_y, int interpolation) {
  const cv::Mat image = cv::imread(from.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw std::runtime_error(from.string() + ": cannot read");
  cv::Mat warped;
  cv::remap(image, warped, map_x, map_y, interpolation, cv::BORDER_CONSTANT, cv::Scalar(0));
  fs::create_directories(to.parent_path());
  if (!cv::imwrite(to.string(), warped)) throw std::runtime_error(to.string() + ": cannot write");
}

}  // namespace

void WriteCahvorScene(const fs::path& scene, const fs::path& out, const std::string& rig_name,
                      const Eigen::Vector3d& R) {
  const io::TraverseManifest manifest = io::ReadTraverseManifest(scene / "traverse");
  const StereoRig* rig = manifest.FindRig(rig_name);
  if (!rig) throw std::runtime_error(scene.string() + ": no rig " + rig_name);
  cv::Mat left_x, left_y, right_x, right_y;
  PinholeMaps(rig->left, R, &left_x, &left_y);
  PinholeMaps(rig->right, R, &right_x, &right_y);

  json traverse = json::parse(ReadFileText(scene / "traverse" / "traverse.json"));
  const CahvorEyes eyes = CahvorEyesOf(*rig, R);
  json frames = json::array();
  for (const json& frame : traverse["frames"]) {
    if (frame["rig"] != rig_name) continue;
    Warp(scene / "traverse" / frame["left"].get<std::string>(), out / "traverse" / frame["left"].get<std::string>(),
         left_x, left_y, cv::INTER_LINEAR);
    Warp(scene / "traverse" / frame["right"].get<std::string>(), out / "traverse" / frame["right"].get<std::string>(),
         right_x, right_y, cv::INTER_LINEAR);
    frames.push_back(frame);
  }
  traverse["frames"] = frames;
  traverse["rigs"] = json::array({{{"name", rig_name}, {"left", CahvModelToJson(eyes.left)},
                                   {"right", CahvModelToJson(eyes.right)}}});
  traverse.erase("primary_rig");
  std::ofstream(out / "traverse" / "traverse.json") << traverse.dump(1);

  json truth = json::parse(ReadFileText(scene / "truth" / "truth.json"));
  json truth_frames = json::array();
  for (const json& frame : truth["frames"]) {
    if (frame["rig"] != rig_name) continue;
    if (frame.contains("depth_left")) {
      const std::string depth = frame["depth_left"].get<std::string>();
      Warp(scene / "truth" / depth, out / "truth" / depth, left_x, left_y, cv::INTER_NEAREST);
    }
    truth_frames.push_back(frame);
  }
  truth["frames"] = truth_frames;
  std::ofstream(out / "truth" / "truth.json") << truth.dump(1);
}

}  // namespace rovernav::testing
