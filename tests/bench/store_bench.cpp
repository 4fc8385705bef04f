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
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "common/postgres_server.h"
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

const io::TraverseManifest& Manifest() {
  static const io::TraverseManifest manifest = [] {
    io::TraverseManifest m;
    m.directory = BenchDir() / "manifest";
    fs::create_directories(m.directory / "locam");
    m.manifest_path = m.directory / "traverse.json";
    m.manifest_sha256 = "bench";
    m.name = "bench";
    m.site = {"bench-site", "Mars", 3396190.0, 0.0, 18.4, 77.5, -2500.0};
    m.rover_name = "bench-rover";
    StereoRig rig;
    rig.name = "locam";
    for (PinholeIntrinsics* k : {&rig.left, &rig.right}) {
      k->width = k->height = kSize;
      k->fx = k->fy = 50.0;
      k->cx = k->cy = 31.5;
    }
    rig.T_right_left = MakeRigid({-0.12, 0, 0}, Eigen::Quaterniond::Identity());
    m.rigs.push_back(rig);
    cv::Mat image(kSize, kSize, CV_8UC1);
    cv::RNG rng(7);
    for (int i = 0; i < kFrames; ++i) {
      io::ManifestFrame frame;
      frame.rig = "locam";
      frame.sol = 1;
      frame.timestamp_s = i;
      char left[64], right[64];
      std::snprintf(left, sizeof left, "locam/%06d_L.png", i);
      std::snprintf(right, sizeof right, "locam/%06d_R.png", i);
      rng.fill(image, cv::RNG::UNIFORM, 0, 255);
      cv::imwrite((m.directory / left).string(), image);
      rng.fill(image, cv::RNG::UNIFORM, 0, 255);
      cv::imwrite((m.directory / right).string(), image);
      frame.left_path = left;
      frame.right_path = right;
      m.frames.push_back(frame);
    }
    return m;
  }();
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
