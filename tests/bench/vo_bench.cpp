// Throughput of SPARTAN's localization pipeline (issue 4 targets: >= 20 stereo frames/s at
// 512x384 on one core, >= 5x faster than OpenCV SIFT detect+compute with a brute-force matcher).
// Frames: KITTI 06 (../shared/data) resized to height 384 and cropped to 512x384 around the
// centre; a translating synthetic texture when the data is absent. Both pipelines run on the
// same frames, single-threaded (cv::setNumThreads(1)), in the same run; medians over repetitions.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vo/kitti_check.h"
#include "vo/stereo_odometry.h"

namespace {

using namespace rovernav;

constexpr int kFrames = 20;

struct Sequence {
  StereoRig rig;
  std::vector<cv::Mat> left, right;
  std::string source;
};

cv::Mat Crop512x384(const cv::Mat& image, double* scale, int* x0) {
  *scale = 384.0 / image.rows;
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(), *scale, *scale, cv::INTER_AREA);
  *x0 = (resized.cols - 512) / 2;
  return resized(cv::Rect(*x0, 0, 512, 384)).clone();
}

Sequence LoadFrames() {
  Sequence sequence;
  const std::string dir = std::string(ROVERNAV_SHARED_DATA) + "/kitti-odometry-06";
  if (std::filesystem::exists(dir + "/calib.txt")) {
    const io::KittiSequence kitti = io::LoadKittiSequence(dir, kFrames);
    double scale = 1;
    int x0 = 0;
    for (std::size_t i = 0; i < kitti.left_paths.size(); ++i) {
      sequence.left.push_back(Crop512x384(cv::imread(kitti.left_paths[i], cv::IMREAD_GRAYSCALE), &scale, &x0));
      sequence.right.push_back(Crop512x384(cv::imread(kitti.right_paths[i], cv::IMREAD_GRAYSCALE), &scale, &x0));
    }
    sequence.rig = kitti.rig;
    for (PinholeIntrinsics* k : {&sequence.rig.left, &sequence.rig.right}) {
      k->width = 512;
      k->height = 384;
      k->fx *= scale;
      k->fy *= scale;
      k->cx = k->cx * scale - x0;
      k->cy *= scale;
    }
    sequence.source = "KITTI 06 frames 0-" + std::to_string(kFrames - 1) + " resized and cropped to 512x384";
    return sequence;
  }
  // Synthetic: band-limited noise seen by a rectified pair, drifting 2 px per frame.
  cv::RNG rng(3);
  cv::Mat coarse(200, 400, CV_32F), texture;
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 255);
  cv::resize(coarse, texture, cv::Size(1600, 800), 0, 0, cv::INTER_CUBIC);
  texture.convertTo(texture, CV_8U);
  for (int i = 0; i < kFrames; ++i) {
    sequence.left.push_back(texture(cv::Rect(100 + 2 * i, 100, 512, 384)).clone());
    sequence.right.push_back(texture(cv::Rect(80 + 2 * i, 100, 512, 384)).clone());  // 20 px disparity
  }
  for (PinholeIntrinsics* k : {&sequence.rig.left, &sequence.rig.right}) {
    *k = PinholeIntrinsics{512, 384, 400, 400, 255.5, 191.5, {}};
  }
  sequence.rig.T_right_left.translation() = Eigen::Vector3d(-0.2, 0, 0);
  sequence.source = "synthetic texture (no KITTI data found)";
  return sequence;
}

const Sequence& Frames() {
  static const Sequence sequence = LoadFrames();
  return sequence;
}

// Frame order 0, 1, ..., n-1, n-2, ..., 1, 0, 1, ...: consecutive frames always adjacent.
int PingPong(std::int64_t step, int n) {
  const std::int64_t period = 2 * (n - 1);
  const std::int64_t k = step % period;
  return static_cast<int>(k < n ? k : period - k);
}

void BM_SpartanVo512x384(benchmark::State& state) {
  cv::setNumThreads(1);
  const Sequence& frames = Frames();
  vo::StereoOdometry odometry(frames.rig, vo::StereoOdometryOptions{});
  std::int64_t step = 0, inliers = 0, features = 0;
  for (auto _ : state) {
    const int i = PingPong(step++, static_cast<int>(frames.left.size()));
    const vo::FrameResult result = odometry.ProcessFrame(frames.left[i], frames.right[i], 0.1 * step);
    inliers += result.inliers;
    features += static_cast<std::int64_t>(result.keypoints_left.size());
  }
  state.counters["inliers"] = benchmark::Counter(static_cast<double>(inliers) / step);
  state.counters["features_left"] = benchmark::Counter(static_cast<double>(features) / step);
}
BENCHMARK(BM_SpartanVo512x384)->Repetitions(5)->ReportAggregatesOnly(true)->Unit(benchmark::kMillisecond);

// The peer: OpenCV SIFT (scale space, orientation) on both images, then BFMatcher knn (k = 2)
// for the same three matching steps (left-right, left t-1 -> t, right t-1 -> t).
void BM_OpenCvSiftBf512x384(benchmark::State& state) {
  cv::setNumThreads(1);
  const Sequence& frames = Frames();
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(1250);
  cv::BFMatcher matcher(cv::NORM_L2);
  cv::Mat previous_left, previous_right;
  std::int64_t step = 0, matches = 0;
  for (auto _ : state) {
    const int i = PingPong(step++, static_cast<int>(frames.left.size()));
    std::vector<cv::KeyPoint> keypoints_left, keypoints_right;
    cv::Mat left, right;
    sift->detectAndCompute(frames.left[i], cv::noArray(), keypoints_left, left);
    sift->detectAndCompute(frames.right[i], cv::noArray(), keypoints_right, right);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(left, right, knn, 2);
    matches += static_cast<std::int64_t>(knn.size());
    if (!previous_left.empty()) {
      matcher.knnMatch(previous_left, left, knn, 2);
      matcher.knnMatch(previous_right, right, knn, 2);
    }
    previous_left = left;
    previous_right = right;
  }
  benchmark::DoNotOptimize(matches);
}
BENCHMARK(BM_OpenCvSiftBf512x384)->Repetitions(5)->ReportAggregatesOnly(true)->Unit(benchmark::kMillisecond);

// Keeps the median real time of each benchmark for the ratio printed after the run.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median") {
        median_ms[run.run_name.function_name] = run.GetAdjustedRealTime();  // milliseconds
        median_cpu_ms[run.run_name.function_name] = run.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> median_ms, median_cpu_ms;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  std::printf("frames: %s\n", Frames().source.c_str());
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double ours = reporter.median_ms["BM_SpartanVo512x384"];
  const double peer = reporter.median_ms["BM_OpenCvSiftBf512x384"];
  if (ours > 0 && peer > 0) {
    std::printf("median SPARTAN VO (Harris fixed point + upright SIFT + chi2 gated matching + RANSAC/Horn): %.2f ms "
                "per stereo frame = %.1f frames/s (target >= 20)\n", ours, 1000.0 / ours);
    std::printf("median OpenCV SIFT detect+compute x2 + BFMatcher knn x3: %.2f ms per stereo frame\n", peer);
    std::printf("ratio: SPARTAN VO is %.1fx faster than the OpenCV SIFT + brute force peer (target >= 5)\n",
                peer / ours);
    // On a shared machine wall time includes waiting for a core; CPU time is the one-core cost.
    const double ours_cpu = reporter.median_cpu_ms["BM_SpartanVo512x384"];
    const double peer_cpu = reporter.median_cpu_ms["BM_OpenCvSiftBf512x384"];
    std::printf("CPU time: SPARTAN VO %.2f ms = %.1f frames/s on one core, peer %.2f ms, ratio %.1fx\n", ours_cpu,
                1000.0 / ours_cpu, peer_cpu, peer_cpu / ours_cpu);
  }
  benchmark::Shutdown();
  return 0;
}
