#include "io/kitti_sequence.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace rovernav::io {
namespace {

namespace fs = std::filesystem;

// Reads the rows of 12 numbers of a KITTI text file, skipping an optional "P0:"-style label.
std::vector<std::vector<double>> ReadRows12(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string word;
    std::vector<double> row;
    while (words >> word) {
      if (!word.empty() && word.back() == ':') continue;
      // The whole word, finite: stod alone reads "1.5x" as 1.5, and "nan" and "inf" as numbers.
      std::size_t used = 0;
      double number = 0;
      try {
        number = std::stod(word, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != word.size() || !std::isfinite(number)) {
        throw InputError(path.string() + ": not a finite number: '" + word + "'");
      }
      row.push_back(number);
    }
    if (row.empty()) continue;
    if (row.size() != 12) throw InputError(path.string() + ": a row has " + std::to_string(row.size()) + " numbers, not 12");
    rows.push_back(row);
  }
  return rows;
}

fs::path FirstExisting(const fs::path& dir, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    if (fs::is_directory(dir / name)) return dir / name;
  }
  throw InputError(dir.string() + ": no image folder (" + *names.begin() + ")");
}

}  // namespace

KittiSequence LoadKittiSequence(const std::string& directory, int max_frames) {
  const fs::path dir(directory);
  const auto calib = ReadRows12(dir / "calib.txt");
  if (calib.size() < 2) throw InputError((dir / "calib.txt").string() + ": needs P0 and P1");
  const fs::path left_dir = FirstExisting(dir, {"image_l", "image_0"});
  const fs::path right_dir = FirstExisting(dir, {"image_r", "image_1"});
  KittiSequence sequence;
  for (int i = 0; max_frames < 0 || i < max_frames; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    if (!fs::exists(left_dir / name) || !fs::exists(right_dir / name)) break;
    sequence.left_paths.push_back((left_dir / name).string());
    sequence.right_paths.push_back((right_dir / name).string());
  }
  if (sequence.left_paths.empty()) throw InputError(left_dir.string() + ": no 000000.png");
  const cv::Mat first = cv::imread(sequence.left_paths[0], cv::IMREAD_GRAYSCALE);
  if (first.empty()) throw InputError(sequence.left_paths[0] + ": cannot decode");
  const auto& p0 = calib[0];
  const auto& p1 = calib[1];
  sequence.rig.name = "kitti";
  for (PinholeIntrinsics* k : {&sequence.rig.left, &sequence.rig.right}) {
    k->width = first.cols;
    k->height = first.rows;
  }
  sequence.rig.left.fx = p0[0];
  sequence.rig.left.fy = p0[5];
  sequence.rig.left.cx = p0[2];
  sequence.rig.left.cy = p0[6];
  sequence.rig.right.fx = p1[0];
  sequence.rig.right.fy = p1[5];
  sequence.rig.right.cx = p1[2];
  sequence.rig.right.cy = p1[6];
  // Rectified pair: P1 = K [I | t] with t_x = -f * baseline.
  sequence.rig.T_right_left = Rigid3d::Identity();
  sequence.rig.T_right_left.translation() = Eigen::Vector3d(p1[3] / p1[0], 0, 0);
  if (std::string problem = sequence.rig.Validate(); !problem.empty()) {
    throw InputError((dir / "calib.txt").string() + ": " + problem);
  }
  if (fs::exists(dir / "poses.txt")) {
    for (const auto& row : ReadRows12(dir / "poses.txt")) {
      if (static_cast<int>(sequence.T_first_left_truth.size()) == static_cast<int>(sequence.left_paths.size())) break;
      Rigid3d T = Rigid3d::Identity();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) T.matrix()(r, c) = row[4 * r + c];
      }
      // KITTI prints rotations to 7 digits; anything further from one is not a pose.
      const Eigen::Matrix3d R = T.linear();
      if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0) {
        throw InputError((dir / "poses.txt").string() + ": pose " + std::to_string(sequence.T_first_left_truth.size()) +
                         " is not a rotation and translation");
      }
      // Re-orthonormalise the 7-digit rotation.
      T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
      sequence.T_first_left_truth.push_back(T);
    }
  }
  return sequence;
}

}  // namespace rovernav::io
