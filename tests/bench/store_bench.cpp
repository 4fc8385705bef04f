// The PostgreSQL back end against SQLite on the same work (issue 32): ingesting a traverse of 200
// stereo frames (400 64x64 PNGs, a transaction per 16 frames) into a fresh store, and reading
// every frame back with its image bytes. The PostgreSQL server is a throwaway cluster on a Unix
// socket (tests/common/postgres_server.h), fsync off as in the tests. Prints the medians and the
// ratios postgres/sqlite, measured in the same run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <unistd.h>

#include "common/postgres_server.h"
#include "common/test_traverse.h"
#include "pipeline/ingest.h"
#include "store/store.h"

namespace {

namespace fs = std::filesystem;
using namespace rovernav;

constexpr int kFrames = 200;
constexpr int kSize = 64;

fs::path BenchDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("rovernav-store-bench-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

testing::PostgresServer& Server() {
  static testing::PostgresServer server;
  return server;
}

// kFrames LocCam pairs of kSize x kSize random texture on one sol (tests/common/test_traverse.h).
const io::TraverseManifest& Manifest() {
  static const io::TraverseManifest manifest = testing::WriteTestTraverse(
      BenchDir() / "manifest", {.name = "bench", .frames = kFrames, .width = kSize, .height = kSize, .sols = 1});
  return manifest;
}

// A fresh, empty store of the back end (0 SQLite, 1 PostgreSQL): its path or URL.
std::string FreshStore(int backend) {
  static int count = 0;
  if (backend == 1) return Server().CreateDatabase("bench" + std::to_string(++count));
  const std::string path = (BenchDir() / ("store" + std::to_string(++count) + ".sqlite")).string();
  return path;
}

void Ingest(const std::string& path) {
  pipeline::IngestOptions options;
  options.show_progress = false;
  options.batch_frames = 16;
  store::Store store(path);
  const auto summary = pipeline::IngestManifest(store, Manifest(), options);
  if (summary.frames_added != kFrames) throw std::runtime_error("not every frame was ingested");
}

void BM_Ingest(benchmark::State& state) {
  const int backend = static_cast<int>(state.range(0));
  if (backend == 1 && !Server().available()) {
    state.SkipWithError(Server().missing().c_str());
    return;
  }
  for (auto _ : state) {
    state.PauseTiming();
    const std::string path = FreshStore(backend);
    state.ResumeTiming();
    Ingest(path);
  }
  state.SetLabel(backend ? "postgres" : "sqlite");
}
BENCHMARK(BM_Ingest)->Arg(0)->Arg(1)->Iterations(1)->Repetitions(5)->ReportAggregatesOnly(true)->Unit(benchmark::kMillisecond);

void BM_ReadFrames(benchmark::State& state) {
  const int backend = static_cast<int>(state.range(0));
  if (backend == 1 && !Server().available()) {
    state.SkipWithError(Server().missing().c_str());
    return;
  }
  const std::string path = FreshStore(backend);
  Ingest(path);
  store::Store store(path, store::OpenMode::kReadOnly);
  const store::TraverseRecord traverse = store.ResolveTraverse("bench");
  std::size_t bytes = 0;
  for (auto _ : state) {
    for (const store::FrameInfo& info : store.ListFrames(traverse.id)) bytes += store.GetFrame(info.id).left_image.size();
  }
  benchmark::DoNotOptimize(bytes);
  state.SetLabel(backend ? "postgres" : "sqlite");
}
BENCHMARK(BM_ReadFrames)->Arg(0)->Arg(1)->Iterations(3)->Repetitions(5)->ReportAggregatesOnly(true)->Unit(benchmark::kMillisecond);

class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median")
        median_ms[run.run_name.function_name + "/" + run.run_name.args] = run.GetAdjustedRealTime();
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> median_ms;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Manifest();  // written before timing starts
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  for (const char* bench : {"BM_Ingest", "BM_ReadFrames"}) {
    const double sqlite = reporter.median_ms[std::string(bench) + "/0"];
    const double postgres = reporter.median_ms[std::string(bench) + "/1"];
    if (sqlite > 0 && postgres > 0) {
      std::printf("median %s (%d frames): sqlite %.1f ms, postgres %.1f ms: postgres/sqlite = %.2f\n", bench, kFrames, sqlite,
                  postgres, postgres / sqlite);
    }
  }
  fs::remove_all(BenchDir());
  benchmark::Shutdown();
  return 0;
}
