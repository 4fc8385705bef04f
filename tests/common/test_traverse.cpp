#include "common/test_traverse.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "core/file_util.h"
#include "core/sha256.h"
#include "store/query.h"
#include "store/store.h"

namespace rovernav::testing {

std::filesystem::path MakeScratchDir(const std::string& name) {
  // The pid keeps concurrent test processes (ctest -j) out of each other's way.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("rovernav-test-" + name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

io::TraverseManifest WriteTestTraverse(const std::filesystem::path& dir, const TestTraverseOptions& options) {
  std::filesystem::create_directories(dir);
  io::TraverseManifest manifest;
  manifest.name = options.name;
  manifest.site = {"TestSite", "Mars", 3396190.0, 0.0, 18.4447, 77.4508, -2500.0};
  manifest.rover_name = "test-rover";
  std::vector<std::string> rig_names = {"locam"};
  if (options.two_rigs) rig_names.push_back("navcam");
  for (const std::string& rig_name : rig_names) {
    StereoRig rig;
    rig.name = rig_name;
    rig.left.width = rig.right.width = options.width;
    rig.left.height = rig.right.height = options.height;
    rig.left.fx = rig.left.fy = rig.right.fx = rig.right.fy = 0.8 * options.width;
    rig.left.cx = rig.right.cx = (options.width - 1) / 2.0;
    rig.left.cy = rig.right.cy = (options.height - 1) / 2.0;
    rig.T_right_left = MakeRigid({-0.12, 0, 0}, Eigen::Quaterniond::Identity());
    // Camera looking forward along the body's x axis: z_cam = x_body, x_cam = -y_body, y_cam = -z_body.
    Eigen::Matrix3d R_body_camera;
    R_body_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    rig.T_body_left = MakeRigid({0.3, 0.06, 0.5}, Eigen::Quaterniond(R_body_camera));
    manifest.rigs.push_back(rig);
    std::filesystem::create_directories(dir / rig_name);
  }
  std::mt19937 rng(options.seed);
  for (int i = 0; i < options.frames; ++i) {
    for (const std::string& rig_name : rig_names) {
      io::ManifestFrame frame;
      frame.rig = rig_name;
      frame.sol = 1 + i * options.sols / std::max(1, options.frames);
      frame.timestamp_s = 10.0 * i;
      char name[64];
      std::snprintf(name, sizeof name, "%s/%04d_L.png", rig_name.c_str(), i);
      frame.left_path = name;
      std::snprintf(name, sizeof name, "%s/%04d_R.png", rig_name.c_str(), i);
      frame.right_path = name;
      for (const std::string& path : {frame.left_path, frame.right_path}) {
        cv::Mat image(options.height, options.width, CV_8U);
        cv::randu(image, 0, 255);
        image.at<std::uint8_t>(0, 0) = static_cast<std::uint8_t>(rng());
        cv::imwrite((dir / path).string(), image);
      }
      frame.T_site_body_truth = MakeRigid({0.5 * i, 0, 0}, Eigen::Quaterniond::Identity());
      frame.T_site_body_prior = MakeRigid({0.51 * i, 0.01 * i, 0}, Eigen::Quaterniond::Identity());
      manifest.frames.push_back(frame);
    }
  }
  manifest.directory = dir;
  manifest.manifest_path = dir / "traverse.json";
  io::WriteTraverseManifest(manifest, manifest.manifest_path);
  return manifest;
}

std::string StoreFingerprint(const std::string& store_path) {
  if (!std::filesystem::exists(store_path)) return "no store";
  store::Database db(store_path, store::OpenMode::kReadOnly);
  std::ostringstream all;
  const auto tables = store::RunReadOnlyQuery(db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  for (const auto& row : tables.rows) {
    const std::string table = row[0].text;
    all << "table " << table << "\n";
    const auto rows = store::RunReadOnlyQuery(db, "SELECT * FROM \"" + table + "\" ORDER BY rowid");
    for (const auto& r : rows.rows) {
      for (const auto& cell : r) all << cell.type << ":" << cell.text << "|";
      all << "\n";
    }
  }
  const std::string text = all.str();
  return Sha256Hex({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
}

int StartWithOutput(const std::vector<std::string>& argv, const std::filesystem::path& out,
                    const std::filesystem::path& err) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int out_fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err_fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out_fd, 1);
    dup2(err_fd, 2);
    std::vector<char*> args;
    for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

BackgroundCommand::BackgroundCommand(const std::string& line, const std::filesystem::path& dir, const std::string& tag)
    : out_(dir / (tag + ".out")), err_(dir / (tag + ".err")) {
  pid_ = StartWithOutput({"/bin/sh", "-c", line}, out_, err_);
}

CommandResult BackgroundCommand::Wait() {
  int status = 0;
  waitpid(pid_, &status, 0);
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  result.out = Out();
  result.err = Err();
  return result;
}

std::string BackgroundCommand::Out() const { return ReadTextOrEmpty(out_); }
std::string BackgroundCommand::Err() const { return ReadTextOrEmpty(err_); }

std::string ReadTextOrEmpty(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

CommandResult RunCommand(const std::string& command_line) {
  const auto dir = std::filesystem::temp_directory_path();
  static int counter = 0;
  const std::string tag = std::to_string(getpid()) + "-" + std::to_string(counter++);
  const auto out_path = dir / ("rovernav-cmd-" + tag + ".out");
  const auto err_path = dir / ("rovernav-cmd-" + tag + ".err");
  const std::string full = command_line + " >" + out_path.string() + " 2>" + err_path.string() + " </dev/null";
  const int status = std::system(full.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadFileText(out_path);
  result.err = ReadFileText(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

}  // namespace rovernav::testing
