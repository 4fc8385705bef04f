#include "stereo/middlebury.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <bit>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"

namespace rovernav::stereo {
namespace {

// Reads one whitespace-delimited token of a PFM header at *pos.
std::string HeaderToken(const std::vector<std::uint8_t>& bytes, std::size_t* pos) {
  while (*pos < bytes.size() && std::isspace(bytes[*pos])) ++*pos;
  std::string token;
  while (*pos < bytes.size() && !std::isspace(bytes[*pos])) token += static_cast<char>(bytes[(*pos)++]);
  return token;
}

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Median CPU time of the calling thread over `repeats` runs. With cv::setNumThreads(1) OpenCV runs
// in this thread, so on an idle machine this is the wall time; on a shared one it is not inflated
// by other processes.
template <typename F>
double MedianTime(int repeats, F&& run) {
  std::vector<double> times;
  for (int i = 0; i < std::max(1, repeats); ++i) {
    const double start = ThreadCpuSeconds();
    run();
    times.push_back(ThreadCpuSeconds() - start);
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

cv::Mat ReadImage(const std::filesystem::path& path, int flags) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": file not found");
  cv::Mat image = cv::imread(path.string(), flags);
  if (image.empty()) throw InputError(path.string() + ": not a readable image");
  return image;
}

}  // namespace

cv::Mat ReadPfm(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = ReadFileBytes(path);
  const std::string name = path.string();
  std::size_t pos = 0;
  const std::string magic = HeaderToken(bytes, &pos);
  if (magic != "Pf") throw InputError(name + ": not a grey PFM (magic '" + magic + "', expected 'Pf')");
  int width = 0, height = 0;
  double scale = 0;
  try {
    width = std::stoi(HeaderToken(bytes, &pos));
    height = std::stoi(HeaderToken(bytes, &pos));
    scale = std::stod(HeaderToken(bytes, &pos));
  } catch (const std::exception&) {
    throw InputError(name + ": garbled PFM header");
  }
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000 || scale == 0) {
    throw InputError(name + ": PFM header has an invalid size or scale");
  }
  ++pos;  // the single whitespace byte that ends the header
  const std::size_t expected = static_cast<std::size_t>(width) * height * 4;
  if (bytes.size() < pos + expected) {
    throw InputError(name + ": truncated PFM (" + std::to_string(bytes.size() - std::min(pos, bytes.size())) +
                     " data bytes, expected " + std::to_string(expected) + ")");
  }
  const bool little = scale < 0;
  const bool swap = little != (std::endian::native == std::endian::little);
  cv::Mat image(height, width, CV_32F);
  for (int row = 0; row < height; ++row) {
    const std::uint8_t* src = bytes.data() + pos + static_cast<std::size_t>(row) * width * 4;
    float* dst = image.ptr<float>(height - 1 - row);  // stored bottom to top
    for (int x = 0; x < width; ++x) {
      std::uint8_t b[4];
      std::memcpy(b, src + 4 * x, 4);
      if (swap) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
      std::memcpy(dst + x, b, 4);
    }
  }
  return image;
}

void WritePfm(const std::filesystem::path& path, const cv::Mat& image) {
  CV_Assert(image.type() == CV_32F && std::endian::native == std::endian::little);
  std::string out = "Pf\n" + std::to_string(image.cols) + " " + std::to_string(image.rows) + "\n-1\n";
  for (int row = image.rows - 1; row >= 0; --row) {
    out.append(reinterpret_cast<const char*>(image.ptr<float>(row)), image.cols * sizeof(float));
  }
  WriteFileAtomic(path, out);
}

MiddleburyCalib ParseMiddleburyCalib(const std::string& text, const std::string& file_name) {
  MiddleburyCalib calib;
  // The rest of the line after "key=", where key starts a line or follows whitespace.
  auto value = [&](const std::string& key) -> std::string {
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
      if (at > 0 && !std::isspace(static_cast<unsigned char>(text[at - 1]))) continue;
      std::size_t i = at + key.size();
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
      if (i >= text.size() || text[i] != '=') continue;
      const std::size_t end = text.find('\n', i);
      return text.substr(i + 1, end == std::string::npos ? std::string::npos : end - i - 1);
    }
    throw InputError(file_name + ": missing '" + key + "='");
  };
  auto number = [&](const std::string& key) {
    double parsed = 0;
    try {
      parsed = std::stod(value(key));
    } catch (const std::logic_error&) {  // invalid_argument, and out_of_range for 1e999
      throw InputError(file_name + ": '" + key + "' is not a number");
    }
    if (!std::isfinite(parsed)) throw InputError(file_name + ": '" + key + "' is not a finite number");
    return parsed;
  };
  // A size or a disparity count: a whole number within ReadPfm's bound on a side (and an int).
  auto count = [&](const std::string& key) {
    const double parsed = number(key);
    if (parsed != std::floor(parsed) || std::abs(parsed) > 100000) {
      throw InputError(file_name + ": '" + key + "' must be a whole number of at most 100000");
    }
    return static_cast<int>(parsed);
  };
  auto matrix = [&](const std::string& key) {
    std::string body = value(key);
    std::replace_if(body.begin(), body.end(), [](char c) { return c == '[' || c == ']' || c == ';'; }, ' ');
    std::istringstream in(body);
    Eigen::Matrix3d K;
    for (int i = 0; i < 9; ++i) {
      if (!(in >> K(i / 3, i % 3))) throw InputError(file_name + ": '" + key + "' is not a 3x3 matrix");
    }
    return K;
  };
  calib.K0 = matrix("cam0");
  calib.K1 = matrix("cam1");
  calib.doffs_px = number("doffs");
  calib.baseline_mm = number("baseline");
  calib.width = count("width");
  calib.height = count("height");
  calib.ndisp = count("ndisp");
  if (!(calib.K0(0, 0) > 0) || !(calib.baseline_mm > 0) || calib.width <= 0 || calib.height <= 0 ||
      calib.ndisp <= 0) {
    throw InputError(file_name + ": focal length, baseline, size and ndisp must be positive");
  }
  return calib;
}

MiddleburyScene LoadMiddleburyScene(const std::filesystem::path& scene_dir) {
  if (!std::filesystem::is_directory(scene_dir)) throw InputError(scene_dir.string() + ": not a directory");
  MiddleburyScene scene;
  scene.name = scene_dir.filename().string();
  if (scene.name.empty()) scene.name = scene_dir.parent_path().filename().string();
  const std::filesystem::path calib_path = scene_dir / "calib.txt";
  scene.calib = ParseMiddleburyCalib(ReadFileText(calib_path), calib_path.string());
  scene.left = ReadImage(scene_dir / "im0.png", cv::IMREAD_COLOR);
  scene.right = ReadImage(scene_dir / "im1.png", cv::IMREAD_COLOR);
  scene.disparity_gt = ReadPfm(scene_dir / "disp0GT.pfm");
  scene.mask_nonocc = ReadImage(scene_dir / "mask0nocc.png", cv::IMREAD_GRAYSCALE);
  const cv::Size size(scene.calib.width, scene.calib.height);
  const std::pair<const char*, cv::Size> checks[] = {{"im0.png", scene.left.size()},
                                                     {"im1.png", scene.right.size()},
                                                     {"disp0GT.pfm", scene.disparity_gt.size()},
                                                     {"mask0nocc.png", scene.mask_nonocc.size()}};
  for (const auto& [file, got] : checks) {
    if (got != size) {
      throw InputError((scene_dir / file).string() + ": size " + std::to_string(got.width) + "x" +
                       std::to_string(got.height) + " disagrees with calib.txt");
    }
  }
  return scene;
}

StereoRig MiddleburyRig(const MiddleburyCalib& calib) {
  StereoRig rig;
  rig.name = "middlebury";
  auto intrinsics = [&](const Eigen::Matrix3d& K) {
    PinholeIntrinsics in;
    in.width = calib.width, in.height = calib.height;
    in.fx = K(0, 0), in.fy = K(1, 1), in.cx = K(0, 2), in.cy = K(1, 2);
    return in;
  };
  rig.left = intrinsics(calib.K0);
  rig.right = intrinsics(calib.K1);
  rig.right.cx = rig.left.cx + calib.doffs_px;  // calib.txt rounds cx1 and doffs separately
  rig.T_right_left = Rigid3d::Identity();
  rig.T_right_left.translation() = Eigen::Vector3d(-calib.baseline_mm / 1000.0, 0, 0);
  return rig;
}

SweepOptions MiddleburyOptions(const MiddleburyCalib& calib, int num_disparities) {
  // Plane k sits at disparity k: Z = f B / (k + doffs) (Middlebury's calib.txt convention).
  const double fB_m = calib.K0(0, 0) * calib.baseline_mm / 1000.0;
  SweepOptions o;
  o.family = PlaneFamily::kFrontoParallel;
  o.num_planes = num_disparities;
  o.max_depth_m = fB_m / calib.doffs_px;
  o.min_depth_m = fB_m / (num_disparities - 1 + calib.doffs_px);
  o.window_size = 5;
  o.cost = CostKind::kZncc;
  o.aggregate = true;
  o.fill_unobserved = true;  // the x < disparity band gets the aggregated guess (bad2 counts it)
  o.occlusion_check = false;
  o.left_right_check = false;
  o.uniqueness_ratio = 0.0;
  o.min_texture_std = 0.0;
  // A one-disparity step costs 3x the map's (P2 as the map's): chosen on Adirondack..Piano,
  // confirmed on PianoL..Teddy (docs/experiments.md).
  o.p1 = 192;
  // All eight SGM paths (the pair is small enough to hold its volume) and two passes of a 5 px
  // median over the winners: passes chosen on the same five scenes within the time budget (1.5x
  // SGBM), each further pass gaining under 0.05 points of bad2 for 0.03 of SGBM's time.
  o.aggregation_paths = 8;
  o.median_px = 5;
  o.median_passes = 2;
  return o;
}

DisparityScores ScoreDisparity(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask_nonocc) {
  CV_Assert(disparity.type() == CV_32F && gt.type() == CV_32F && mask_nonocc.type() == CV_8U);
  CV_Assert(disparity.size() == gt.size() && gt.size() == mask_nonocc.size());
  std::int64_t total = 0, bad = 0, valid = 0;
  double abs_sum = 0;
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      const float g = gt.at<float>(y, x);
      if (mask_nonocc.at<std::uint8_t>(y, x) != 255 || !std::isfinite(g)) continue;
      ++total;
      const float d = disparity.at<float>(y, x);
      if (!(d >= 0) || !std::isfinite(d)) {
        ++bad;
        continue;
      }
      ++valid;
      const double err = std::abs(d - g);
      abs_sum += err;
      if (err > 2.0) ++bad;
    }
  }
  DisparityScores s;
  if (total == 0) return s;
  s.bad2_pct = 100.0 * bad / total;
  s.avgerr_px = valid > 0 ? abs_sum / valid : 0;
  s.density = static_cast<double>(valid) / total;
  return s;
}

cv::Ptr<cv::StereoSGBM> MakeSgbmPeer(int num_disparities) {
  return cv::StereoSGBM::create(0, num_disparities, 5, 8 * 3 * 25, 32 * 3 * 25, 1, 0, 10, 100, 2,
                                cv::StereoSGBM::MODE_SGBM_3WAY);
}

cv::Mat RunSgbmPeer(cv::StereoSGBM& sgbm, const cv::Mat& left, const cv::Mat& right) {
  cv::Mat fixed, disparity;
  sgbm.compute(left, right, fixed);
  fixed.convertTo(disparity, CV_32F, 1.0 / 16);
  disparity.setTo(std::numeric_limits<float>::quiet_NaN(), fixed < 0);
  return disparity;
}

cv::Mat RunSgbmPeer(const cv::Mat& left, const cv::Mat& right, int num_disparities) {
  return RunSgbmPeer(*MakeSgbmPeer(num_disparities), left, right);
}

MiddleburyEvaluation EvaluateMiddlebury(const std::filesystem::path& scene_dir, int repeats) {
  const MiddleburyScene scene = LoadMiddleburyScene(scene_dir);
  MiddleburyEvaluation ev;
  ev.scene = scene.name;
  ev.num_disparities = (scene.calib.ndisp + 15) / 16 * 16;  // StereoSGBM needs a multiple of 16
  const StereoRig rig = MiddleburyRig(scene.calib);
  const SpaceSweep sweep(MiddleburyOptions(scene.calib, ev.num_disparities));

  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  DepthResult depth;
  ev.ours.time_s = MedianTime(repeats, [&] { depth = sweep.Run(scene.left, scene.right, rig); });
  // The matcher is made once and kept, as the sweep keeps its volume from run to run.
  const cv::Ptr<cv::StereoSGBM> sgbm = MakeSgbmPeer(ev.num_disparities);
  cv::Mat sgbm_disparity;
  ev.sgbm.time_s = MedianTime(repeats, [&] { sgbm_disparity = RunSgbmPeer(*sgbm, scene.left, scene.right); });
  cv::setNumThreads(threads);

  // Depth back to disparity: d = f B / Z - doffs.
  const double fB_m = scene.calib.K0(0, 0) * scene.calib.baseline_mm / 1000.0;
  cv::Mat ours(depth.depth_m.size(), CV_32F);
  for (int y = 0; y < ours.rows; ++y) {
    for (int x = 0; x < ours.cols; ++x) {
      const float z = depth.depth_m.at<float>(y, x);
      ours.at<float>(y, x) = std::isnan(z) ? z : static_cast<float>(fB_m / z - scene.calib.doffs_px);
    }
  }
  const double t_ours = ev.ours.time_s, t_sgbm = ev.sgbm.time_s;
  ev.ours = ScoreDisparity(ours, scene.disparity_gt, scene.mask_nonocc);
  ev.sgbm = ScoreDisparity(sgbm_disparity, scene.disparity_gt, scene.mask_nonocc);
  ev.ours.time_s = t_ours;
  ev.sgbm.time_s = t_sgbm;
  ev.time_ratio = t_sgbm > 0 ? t_ours / t_sgbm : 0;
  ev.workload = depth.workload;
  return ev;
}

}  // namespace rovernav::stereo
