// Space sweep on one unrectified 1024x1024 pair with 128 planes against OpenCV's StereoSGBM on the
// rectified version of the same pair (128 disparities), one thread each, in the same run.
// Then the whole pass `rovernav map` runs by default (the ground fit's coarse sweep, 160
// ground-parallel planes with a 17 px window, left-right check, sub-plane refinement on 5 px,
// speckles, hole filling) against SGBM, both with two threads, in wall time (issue 29's
// target: <= 1.5 s a NavCam pair on the 2-core machine).
// Prints the median times, their ratios, the process's peak resident memory after each method and
// the kernel's streamed bytes per pixel-plane against the minimum of one 16-bit cost.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "common/synthetic_stereo.h"
#include "stereo/ground_fit.h"
#include "stereo/middlebury.h"
#include "stereo/space_sweep.h"

namespace {

using namespace rovernav;
using namespace rovernav::stereo;

struct Scene {
  StereoRig rig;
  cv::Mat left, right;            // unrectified
  cv::Mat left_rect, right_rect;  // rectified for SGBM
  SweepOptions options;
};

// A NavCam-like rig (1024x1024, f 1000 px, baseline 0.2 m, right camera yawed 1 degree and pitched
// 0.5 degree) 1.5 m above a textured ground, looking down 30 degrees, with a box face at 3 m.
const Scene& GetScene() {
  static const Scene scene = [] {
    Scene s;
    PinholeIntrinsics in;
    in.width = in.height = 1024;
    in.fx = in.fy = 1000, in.cx = 511.5, in.cy = 511.5;
    s.rig.name = "navcam-like";
    s.rig.left = s.rig.right = in;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(1.0 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    s.rig.T_right_left.linear() = R;
    s.rig.T_right_left.translation() = R * Eigen::Vector3d(-0.2, 0, 0);

    const double pitch = 30 * M_PI / 180, height_m = 1.5;
    const Eigen::Vector3d up(0, -std::cos(pitch), -std::sin(pitch));
    rovernav::testing::TexturedPlane ground;
    ground.texel_m = 0.004;
    ground.texture = rovernav::testing::RandomTexture(2500, 2500, 21);
    ground.e1 = Eigen::Vector3d::UnitX();
    ground.e2 = up.cross(ground.e1).normalized();
    ground.origin = -height_m * up - 5.0 * ground.e1;
    rovernav::testing::TexturedPlane box;
    box.texel_m = 0.003;
    box.texture = rovernav::testing::RandomTexture(300, 200, 22);
    box.e1 = Eigen::Vector3d::UnitX(), box.e2 = Eigen::Vector3d::UnitY();
    box.origin = Eigen::Vector3d(-0.6, 0.3, 3.0);
    s.left = cv::Mat(1024, 1024, CV_8U, cv::Scalar(0));
    s.right = s.left.clone();
    for (const auto& [image, T] : {std::pair{&s.left, Rigid3d::Identity()}, std::pair{&s.right, s.rig.T_right_left}}) {
      rovernav::testing::DrawPlane(ground, in, T, image, nullptr);
      rovernav::testing::DrawPlane(box, in, T, image, nullptr);
    }
    s.options.min_depth_m = 1.5, s.options.max_depth_m = 12.0, s.options.num_planes = 128;
    s.options.left_right_check = false;  // one sweep, as SGBM computes one disparity map

    cv::Mat K, D = cv::Mat::zeros(1, 5, CV_64F), Rc, Tc, R1, R2, P1, P2, Q, m1x, m1y, m2x, m2y;
    cv::eigen2cv(in.K(), K);
    cv::eigen2cv(Eigen::Matrix3d(R), Rc);
    cv::eigen2cv(Eigen::Vector3d(s.rig.T_right_left.translation()), Tc);
    cv::stereoRectify(K, D, K, D, cv::Size(1024, 1024), Rc, Tc, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0);
    cv::initUndistortRectifyMap(K, D, R1, P1, cv::Size(1024, 1024), CV_32FC1, m1x, m1y);
    cv::initUndistortRectifyMap(K, D, R2, P2, cv::Size(1024, 1024), CV_32FC1, m2x, m2y);
    cv::remap(s.left, s.left_rect, m1x, m1y, cv::INTER_LINEAR);
    cv::remap(s.right, s.right_rect, m2x, m2y, cv::INTER_LINEAR);
    return s;
  }();
  return scene;
}

std::map<std::string, std::vector<double>> g_times_s;
std::map<std::string, double> g_peak_rss_mb;

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kilobytes on Linux
}

// Thread CPU time: with cv::setNumThreads(1) both methods run in this thread, and a shared machine's
// other processes do not inflate it (on an idle machine it equals the wall time).
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <typename F>
void Timed(benchmark::State& state, const std::string& name, F&& run) {
  cv::setNumThreads(1);
  for (auto _ : state) {
    const double start = ThreadCpuSeconds();
    run();
    const double s = ThreadCpuSeconds() - start;
    state.SetIterationTime(s);
    g_times_s[name].push_back(s);
  }
  g_peak_rss_mb[name] = PeakRssMb();
  state.counters["peak_rss_MB"] = g_peak_rss_mb[name];
}

void BM_SpaceSweep(benchmark::State& state) {
  const Scene& s = GetScene();
  const SpaceSweep sweep(s.options);
  int valid = 0;
  bool fast = true;
  Timed(state, "sweep", [&] {
    const DepthResult r = sweep.Run(s.left, s.right, s.rig);
    valid = r.valid_pixels, fast = r.workload.rectified_fast_path;
  });
  state.counters["valid_frac"] = valid / (1024.0 * 1024.0);
  state.counters["fast_path"] = fast;
}

void BM_SpaceSweepLeftRight(benchmark::State& state) {
  const Scene& s = GetScene();
  SweepOptions o = s.options;
  o.left_right_check = true;
  const SpaceSweep sweep(o);
  Timed(state, "sweep_lr", [&] { benchmark::DoNotOptimize(sweep.Run(s.left, s.right, s.rig)); });
}

void BM_StereoSgbmRectified(benchmark::State& state) {
  const Scene& s = GetScene();
  Timed(state, "sgbm", [&] { benchmark::DoNotOptimize(RunSgbmPeer(s.left_rect, s.right_rect, 128)); });
}

// The map's default sweep (docs/config.md `rovernav map`) on the scene's ground.
SweepOptions MapDefaults() {
  SweepOptions o;
  o.family = PlaneFamily::kGroundParallel;
  const double pitch = 30 * M_PI / 180;
  o.ground.up_left = Eigen::Vector3d(0, -std::cos(pitch), -std::sin(pitch));
  o.ground.camera_height_m = 1.5;
  o.min_height_m = -0.3, o.max_height_m = 0.8, o.num_planes = 160;
  o.window_size = 17, o.refine_window_size = 5;
  o.refine_step_px = 0.5;
  o.speckle_max_px = 100;
  o.uniqueness_ratio = 0.05;
  o.fill_max_px = 64;
  return o;
}

template <typename F>
void TimedWall(benchmark::State& state, const std::string& name, int threads, F&& run) {
  cv::setNumThreads(threads);
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    run();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(s);
    g_times_s[name].push_back(s);
  }
  g_peak_rss_mb[name] = PeakRssMb();
  state.counters["peak_rss_MB"] = g_peak_rss_mb[name];
  cv::setNumThreads(1);
}

// `rovernav map`'s pass: the planes fitted to the ground in view (stereo/ground_fit.h), then the sweep.
DepthResult MapPass(const Scene& s) {
  SweepOptions o = MapDefaults();
  if (const auto fit = FitGroundPlane(s.left, s.right, s.rig, o.ground)) o = WithFittedGround(o, *fit);
  return SpaceSweep(o).Run(s.left, s.right, s.rig);
}

int g_map_valid = 0;
void BM_MapPassTwoThreads(benchmark::State& state) {
  const Scene& s = GetScene();
  TimedWall(state, "map2", 2, [&] { g_map_valid = MapPass(s).valid_pixels; });
  state.counters["valid_frac"] = g_map_valid / (1024.0 * 1024.0);
}

void BM_MapPassOneThread(benchmark::State& state) {
  const Scene& s = GetScene();
  Timed(state, "map1", [&] { benchmark::DoNotOptimize(MapPass(s)); });
}

// The same pass without the sub-plane refinement and speckles: the anytime model's refinement factor.
void BM_MapPassNoRefinementOneThread(benchmark::State& state) {
  const Scene& s = GetScene();
  SweepOptions o = MapDefaults();
  o.refine_step_px = 0, o.speckle_max_px = 0, o.fill_max_px = 0;
  const SpaceSweep sweep(o);
  Timed(state, "map1_plain", [&] { benchmark::DoNotOptimize(sweep.Run(s.left, s.right, s.rig)); });
}

void BM_StereoSgbmTwoThreads(benchmark::State& state) {
  const Scene& s = GetScene();
  TimedWall(state, "sgbm2", 2,
            [&] { benchmark::DoNotOptimize(RunSgbmPeer(s.left_rect, s.right_rect, 128)); });
}

BENCHMARK(BM_SpaceSweep)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SpaceSweepLeftRight)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoSgbmRectified)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MapPassTwoThreads)->UseManualTime()->Iterations(5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoSgbmTwoThreads)->UseManualTime()->Iterations(5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MapPassOneThread)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MapPassNoRefinementOneThread)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  GetScene();  // render outside the timings
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const double sweep = Median(g_times_s["sweep"]), sweep_lr = Median(g_times_s["sweep_lr"]),
               sgbm = Median(g_times_s["sgbm"]);
  std::printf("\n1024x1024, 128 planes / disparities, one thread, thread CPU time, medians of 3:\n");
  std::printf("  space sweep (unrectified, 5-path SGM) %.3f s   peak RSS after it %.0f MB\n", sweep,
              g_peak_rss_mb["sweep"]);
  std::printf("  + left-right check (two sweeps)       %.3f s   peak RSS after it %.0f MB\n", sweep_lr,
              g_peak_rss_mb["sweep_lr"]);
  std::printf("  StereoSGBM 3-way on the rectified pair %.3f s  peak RSS after it %.0f MB\n", sgbm,
              g_peak_rss_mb["sgbm"]);
  if (sgbm > 0) {
    std::printf("  ratio sweep / sgbm %.2f, sweep+lr / sgbm %.2f\n", sweep / sgbm, sweep_lr / sgbm);
  }
  const double map2 = Median(g_times_s["map2"]), map1 = Median(g_times_s["map1"]),
               sgbm2 = Median(g_times_s["sgbm2"]);
  std::printf(
      "\nThe map's whole pass (ground fit, 160 ground-parallel planes, both sweeps, refinement, left-right\n"
      "check, speckles, filling), wall time with cv::setNumThreads(2), medians of 5 (one thread: thread CPU, of 3):\n");
  std::printf("  map pass, 2 threads                    %.3f s   (%.0f %% of pixels valid)\n", map2,
              100.0 * g_map_valid / (1024.0 * 1024.0));
  const double map1_plain = Median(g_times_s["map1_plain"]);
  std::printf("  map pass, 1 thread (CPU)               %.3f s\n", map1);
  std::printf(
      "  without refinement and speckles (CPU)  %.3f s   (anytime: %.2e s per pixel-plane, refinement "
      "x%.2f)\n",
      map1_plain, map1_plain / (2.0 * 1024 * 1024 * 160), map1_plain > 0 ? map1 / map1_plain : 0.0);
  std::printf("  StereoSGBM 3-way, 2 threads            %.3f s\n", sgbm2);
  if (sgbm2 > 0) std::printf("  ratio map pass / sgbm (2 threads) %.2f\n", map2 / sgbm2);
  // Bytes the resampling kernel moves per (pixel, plane) and sweep, from its buffers' layout
  // (sweep_kernel.cpp), against the minimum of one 16-bit cost written and read once. This VM has
  // no hardware counters (perf stat: instructions <not supported>), so these are counted from the
  // code, not measured; the per-row working sets say what stays in cache.
  const double warped = 1 + 2 * 1.0;  // the strip written by the warp, read entering and leaving the window
  const double sums = 3 * 4 * 2;      // three float vertical sums per padded pixel, read and written per row
  const double cost = 2 * 2 + 2;      // the plane-major cost row written and read, its transpose written
  const double sgm = 5 * 2 * 2 + 2 * 2 * 2;  // five path rows read and written, the cost and sum rows read
  const double total = warped + sums + cost + sgm;
  std::printf(
      "  kernel moves ~%.0f B per pixel-plane (warp strips %.0f, window sums %.0f, cost %.0f, SGM %.0f),\n"
      "  %.0fx the minimum of 4 B (an int16 cost written and read); per row the working set is\n"
      "  %.1f MB of sums + %.1f MB of SGM paths at 1024 px x 160 planes, two warp strips %.1f MB\n",
      total, warped, sums, cost, sgm, total / 4.0, 3 * 4 * 1028 * 160 / 1e6, 7 * 2 * 1026 * 162 / 1e6,
      2 * 16 * 1024 * 160 / 1e6);
  return 0;
}
