// Replay throughput of the timing emulator (issue 7 target: >= 1000 steps/s). The peer is the
// work one step stands for: OpenCV's Harris on one 512x384 LocCam image, measured in the same run.
// Prints medians over repetitions and the ratio (predicted steps per Harris-image time).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>

#include "fpga_model/replay.h"
#include "pipeline/replay_stage.h"
#include "store/store.h"

namespace {

using namespace rovernav::fpga;

std::vector<Workload> Sol(int steps) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> features(600, 2000);
  std::vector<Workload> out;
  for (int i = 0; i < steps; ++i) {
    Workload w = Workload::Paper(i % 20 == 19 ? PaperCase::kMapping : PaperCase::kLocalization);
    if (w.mode == Mode::kLocalization) {
      const int64_t n = features(rng);
      w.corners_after_selection = w.descriptors = 2 * n;
      w.pairs_per_matching_step.assign(3, n * n);
    }
    out.push_back(w);
  }
  return out;
}

void BM_ReplaySteps200(benchmark::State& state) {
  const std::vector<Workload> sol = Sol(200);
  const Target target = Target::FromName("v5qv");
  const Partition partition = Partition::Figure3();
  for (auto _ : state) {
    auto steps = ReplaySteps(sol, target, partition, Budget{});
    ReplaySummary summary = Summarize(steps);
    benchmark::DoNotOptimize(summary);
  }
  state.counters["steps_per_s"] = benchmark::Counter(200.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplaySteps200)->Repetitions(5)->ReportAggregatesOnly(true)->Unit(benchmark::kMicrosecond);

void BM_OpenCvHarris512x384(benchmark::State& state) {
  cv::Mat image(384, 512, CV_8UC1);
  cv::randu(image, 0, 255);
  cv::Mat response;
  for (auto _ : state) {
    cv::cornerHarris(image, response, 5, 5, 0.04);
    benchmark::DoNotOptimize(response.data);
  }
}
BENCHMARK(BM_OpenCvHarris512x384)->Repetitions(5)->ReportAggregatesOnly(true)->Unit(benchmark::kMicrosecond);

// Keeps the median real time of each benchmark for the ratio printed after the run.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median")
        median_s[run.run_name.function_name] = run.GetAdjustedRealTime() * 1e-6;  // microseconds
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> median_s;
};

// `rovernav replay --sol N` end to end on a stored sol: read the workload counters, predict, write
// the run and its steps. Registered when --store=PATH --traverse=NAME --sol=N are given (a copy of
// the store is advisable: every iteration adds a replay run).
struct StoreSol {
  std::string path, traverse;
  int sol = -1;
};

void BM_ReplaySolFromStore(benchmark::State& state, StoreSol sol) {
  rovernav::store::Store store(sol.path);
  rovernav::pipeline::SolReplayOptions options;
  options.traverse = sol.traverse;
  options.sol = sol.sol;
  std::size_t steps = 0;
  for (auto _ : state) {
    const auto replay = rovernav::pipeline::ReplaySol(store, options);
    steps = replay.steps.size();
    benchmark::DoNotOptimize(replay.summary);
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps) * state.iterations(), benchmark::Counter::kIsRate);
}

// Takes --store=, --traverse=, --sol= out of argv (Google Benchmark rejects unknown flags).
StoreSol ParseStoreSol(int* argc, char** argv) {
  StoreSol sol;
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--store=", 0) == 0) sol.path = arg.substr(8);
    else if (arg.rfind("--traverse=", 0) == 0) sol.traverse = arg.substr(11);
    else if (arg.rfind("--sol=", 0) == 0) sol.sol = std::stoi(arg.substr(6));
    else argv[kept++] = argv[i];
  }
  *argc = kept;
  return sol;
}

}  // namespace

int main(int argc, char** argv) {
  const StoreSol store_sol = ParseStoreSol(&argc, argv);
  if (!store_sol.path.empty())
    benchmark::RegisterBenchmark("BM_ReplaySolFromStore", BM_ReplaySolFromStore, store_sol)
        ->Repetitions(5)
        ->ReportAggregatesOnly(true)
        ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double replay = reporter.median_s["BM_ReplaySteps200"], harris = reporter.median_s["BM_OpenCvHarris512x384"];
  if (replay > 0 && harris > 0) {
    const double per_step = replay / 200.0;
    std::printf("median replay: %.0f steps/s (%.2f us per step; target >= 1000 steps/s)\n", 1.0 / per_step, per_step * 1e6);
    std::printf("median OpenCV cornerHarris 512x384: %.1f us; replaying a step costs %.4f of one Harris image (ratio %.0fx faster)\n",
                harris * 1e6, per_step / harris, harris / per_step);
  }
  benchmark::Shutdown();
  return 0;
}
