// Throughput of the stereo obstacle detector (001_e93c7ad28761889e.txt section 2; issue 6 target:
// >= 10 frames/s at 512x384 on one core for segmentation, matching, height and the grid update).
// Frames: a ray-cast 512x384 pair of textured ground with eight textured boxes 2-9 m ahead (the
// hazard tests' renderer). Ours three times: the default (dense block matching), dense semi-global
// matching (detector.dense.matcher sgbm) and the paper's FAST + SIFT corners. Peer, in the same
// run: OpenCV SIFT detect+compute over both full images plus a brute-force ratio-test match, i.e.
// the whole-image feature matching that the paper's box matching (2.2.1) avoids. Single-threaded
// (cv::setNumThreads(1)); medians.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "common/synthetic_stereo.h"
#include "hazard/obstacle_detector.h"
#include "hazard/occupancy_grid.h"

namespace {

using namespace rovernav;

struct Scene {
  StereoRig rig = rovernav::testing::MastRig();
  Rigid3d T_site_body = Rigid3d::Identity();
  cv::Mat left, right;
  Scene() {
    const std::vector<rovernav::testing::SyntheticBox> boxes = {
        {{2.5, 0.6}, {0.3, 0.3}, 0.2},  {{3.0, -0.5}, {0.4, 0.3}, 0.3}, {{4.0, 1.2}, {0.5, 0.4}, 0.25},
        {{5.0, -1.0}, {0.4, 0.4}, 0.4}, {{6.0, 0.3}, {0.6, 0.5}, 0.35}, {{7.0, -2.0}, {0.5, 0.5}, 0.3},
        {{8.0, 1.8}, {0.7, 0.6}, 0.5},  {{9.0, -0.4}, {0.6, 0.6}, 0.45}};
    rovernav::testing::RenderBoxPair(rig, T_site_body, boxes, &left, &right);
  }
};

const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

void DetectAndGridUpdate(benchmark::State& state, bool dense,
                         hazard::DetectorOptions::Dense::Matcher matcher =
                             hazard::DetectorOptions::Dense::Matcher::kBlockMatching) {
  cv::setNumThreads(1);
  const Scene& scene = GetScene();
  hazard::DetectorOptions options;
  options.dense.enabled = dense;
  options.dense.matcher = matcher;
  const hazard::ObstacleDetector detector(scene.rig, options);
  hazard::GridOptions grid_options;
  grid_options.origin_xy_m = {-20, -20};
  grid_options.width_cells = grid_options.height_cells = 400;
  hazard::OccupancyGrid grid(grid_options);
  int candidates = 0;
  hazard::Workload workload;
  for (auto _ : state) {
    const hazard::FrameDetections detections = detector.Detect(scene.left, scene.right, scene.T_site_body);
    const hazard::GridUpdate update = grid.Update(detections, scene.T_site_body, scene.rig);
    benchmark::DoNotOptimize(update.cells_in_fov);
    candidates = static_cast<int>(detections.candidates.size());
    workload = detections.workload;
  }
  state.counters["candidates"] = candidates;
  state.counters["boxes"] = workload.boxes;
  state.counters["descriptors"] = workload.descriptors;
  state.counters["pairs_compared"] = static_cast<double>(workload.pairs_compared);
  state.counters["points"] = workload.points_triangulated;
  state.counters["frames_per_s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}
// The default detector: dense block matching.
void BM_DetectAndGridUpdate(benchmark::State& state) { DetectAndGridUpdate(state, true); }
BENCHMARK(BM_DetectAndGridUpdate)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
// Dense semi-global matching, `rovernav hazard` with detector.dense.matcher sgbm.
void BM_DetectAndGridUpdateSgbm(benchmark::State& state) {
  DetectAndGridUpdate(state, true, hazard::DetectorOptions::Dense::Matcher::kSemiGlobal);
}
BENCHMARK(BM_DetectAndGridUpdateSgbm)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
// The paper's FAST + SIFT corners (2.2.2), `rovernav hazard` with detector.dense.enabled false.
void BM_DetectAndGridUpdateCorners(benchmark::State& state) { DetectAndGridUpdate(state, false); }
BENCHMARK(BM_DetectAndGridUpdateCorners)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_OpenCvSiftWholeImage(benchmark::State& state) {
  cv::setNumThreads(1);
  const Scene& scene = GetScene();
  cv::Mat left, right;
  cv::cvtColor(scene.left, left, cv::COLOR_BGR2GRAY);
  cv::cvtColor(scene.right, right, cv::COLOR_BGR2GRAY);
  const cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  cv::BFMatcher matcher(cv::NORM_L2);
  for (auto _ : state) {
    std::vector<cv::KeyPoint> kl, kr;
    cv::Mat dl, dr;
    sift->detectAndCompute(left, cv::noArray(), kl, dl);
    sift->detectAndCompute(right, cv::noArray(), kr, dr);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(dl, dr, knn, 2);
    int good = 0;
    for (const auto& m : knn) good += m.size() == 2 && m[0].distance < 0.8f * m[1].distance;
    benchmark::DoNotOptimize(good);
  }
  state.counters["frames_per_s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_OpenCvSiftWholeImage)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

// Prints frames/s of both and their ratio from the medians.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.aggregate_name != "median") continue;
      // CPU time: the machine is shared, wall time includes waiting for the core.
      const double seconds = run.GetAdjustedCPUTime() / 1e3;  // kMillisecond
      const double wall_s = run.GetAdjustedRealTime() / 1e3;
      if (run.run_name.function_name == "BM_DetectAndGridUpdate") ours_s_ = seconds, ours_wall_s_ = wall_s;
      if (run.run_name.function_name == "BM_DetectAndGridUpdateCorners") corners_s_ = seconds;
      if (run.run_name.function_name == "BM_DetectAndGridUpdateSgbm") sgbm_s_ = seconds;
      if (run.run_name.function_name == "BM_OpenCvSiftWholeImage") peer_s_ = seconds;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    if (ours_s_ > 0 && peer_s_ > 0) {
      std::printf("hazard Detect+grid: %.1f frames/s of CPU time (%.1f wall; median, 512x384, 1 thread; "
                  "target >= 10)\n", 1 / ours_s_, 1 / ours_wall_s_);
      std::printf("OpenCV SIFT whole-image stereo matching: %.1f frames/s; ratio ours/peer = %.2fx\n",
                  1 / peer_s_, peer_s_ / ours_s_);
    }
    if (sgbm_s_ > 0 && peer_s_ > 0) {
      std::printf("hazard Detect+grid, semi-global matching (dense.matcher sgbm): %.1f frames/s; ratio to peer = %.2fx\n",
                  1 / sgbm_s_, peer_s_ / sgbm_s_);
    }
    if (corners_s_ > 0 && peer_s_ > 0) {
      std::printf("hazard Detect+grid, FAST + SIFT corners (dense.enabled false): %.1f frames/s; ratio to peer = %.2fx\n",
                  1 / corners_s_, peer_s_ / corners_s_);
    }
  }

 private:
  double ours_s_ = 0, ours_wall_s_ = 0, corners_s_ = 0, sgbm_s_ = 0, peer_s_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
