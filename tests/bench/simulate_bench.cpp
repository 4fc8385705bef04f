// rovernav simulate throughput: a `rocky` traverse with LocCam + NavCam frames every 0.5 m
// (issue 3 target: 100 m in < 3 min on 2 cores). Prints frames/s, peak RSS and the ratio of the
// per-frame render time to an OpenCV peer (warpPerspective of a NavCam-sized ground texture,
// the cheapest way to synthesise a view of a plane) measured in the same run.
// ROVERNAV_SIM_BENCH_LENGTH_M overrides the length (default 100).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include <vector>

#include "sim/simulator.h"

namespace {

double g_seconds_per_frame = 0;  // all four images of a frame
double g_peer_seconds = 0;       // one 1024x1024 warp

// User + system CPU seconds of this process: on the shared machine, wall time depends on the load,
// CPU time much less so (the 2-core wall time is bounded below by cpu_s / 2).
double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

void BM_SimulateRocky(benchmark::State& state) {
  const char* env = std::getenv("ROVERNAV_SIM_BENCH_LENGTH_M");
  const double length_m = env != nullptr ? std::atof(env) : 100.0;
  rovernav::sim::SimOptions options = rovernav::sim::Preset("rocky");
  options.path.length_m = length_m;
  options.path.frame_spacing_m = 0.5;
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("rovernav_sim_bench_" + std::to_string(::getpid()));
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    const double cpu0 = CpuSeconds();
    const rovernav::sim::SimulationSummary summary = rovernav::sim::Simulate(options, out, 2);
    state.counters["frames"] = summary.frames;
    state.counters["frames_per_s"] = summary.frames / summary.seconds;
    state.counters["wall_s"] = summary.seconds;
    state.counters["cpu_s"] = CpuSeconds() - cpu0;
    g_seconds_per_frame = summary.seconds / std::max(1, summary.frames);
  }
  state.counters["peak_rss_mb"] = PeakRssMb();
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_SimulateRocky)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_OpenCvWarpPeer(benchmark::State& state) {
  cv::Mat texture(2048, 2048, CV_8U);
  cv::randu(texture, 0, 255);
  cv::Mat out;
  const cv::Matx33d H(0.5, 0.1, 10, 0.0, 0.8, 20, 0.0, 0.0004, 1);
  std::vector<double> times;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    cv::warpPerspective(texture, out, H, cv::Size(1024, 1024), cv::INTER_LINEAR);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(out.data);
  }
  std::sort(times.begin(), times.end());
  g_peer_seconds = times[times.size() / 2];  // median
}
BENCHMARK(BM_OpenCvWarpPeer)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (g_seconds_per_frame > 0 && g_peer_seconds > 0)
    std::printf("simulate: %.3f s per frame (LocCam + NavCam stereo), %.1f frames/s; OpenCV warpPerspective "
                "1024x1024 median %.4f s; ratio frame / warp = %.0f; peak RSS %.0f MB\n",
                g_seconds_per_frame, 1 / g_seconds_per_frame, g_peer_seconds, g_seconds_per_frame / g_peer_seconds,
                PeakRssMb());
  return 0;
}
