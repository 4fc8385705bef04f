#include "common/rock_masks.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "core/file_util.h"

namespace rovernav::testing {
namespace fs = std::filesystem;

std::vector<int> WriteRockMaskPairs(const fs::path& scene_dir, const fs::path& out_dir, int count, int min_rock_px) {
  const nlohmann::json truth = nlohmann::json::parse(ReadFileText(scene_dir / "truth" / "truth.json"));
  const nlohmann::json manifest = nlohmann::json::parse(ReadFileText(scene_dir / "traverse" / "traverse.json"));
  fs::create_directories(out_dir);
  std::vector<int> rock_pixels;
  for (const auto& f : truth["frames"]) {
    if (!f.contains("labels_left")) continue;
    for (const auto& m : manifest["frames"]) {
      if (m["timestamp_s"] != f["timestamp_s"] || m["rig"] != f["rig"]) continue;
      const fs::path left_path = scene_dir / "traverse" / m["left"].get<std::string>();
      const fs::path labels_path = scene_dir / "truth" / f["labels_left"].get<std::string>();
      const cv::Mat left = cv::imread(left_path.string(), cv::IMREAD_COLOR);
      const cv::Mat labels = cv::imread(labels_path.string(), cv::IMREAD_GRAYSCALE);
      if (left.empty() || labels.size() != left.size())
        throw std::runtime_error(left_path.string() + " or " + labels_path.string() + ": unreadable or sizes differ");
      if (cv::countNonZero(labels == 1) < min_rock_px) continue;
      cv::Mat mask(left.size(), CV_8UC3, cv::Scalar(0, 0, 0));
      mask.setTo(cv::Scalar(0, 255, 255), labels == 1);
      const std::string n = std::to_string(rock_pixels.size() + 1);
      cv::imwrite((out_dir / ("img_" + n + ".png")).string(), left);
      cv::imwrite((out_dir / ("mask_" + n + ".png")).string(), mask);
      rock_pixels.push_back(cv::countNonZero(labels == 1));
      if (static_cast<int>(rock_pixels.size()) == count) return rock_pixels;
    }
  }
  return rock_pixels;
}

}  // namespace rovernav::testing
