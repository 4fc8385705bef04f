// Ingest throughput (issue 27 target: 1000 PDS products at least as fast as 1000 manifest frames).
// Both sides are small 64x64 images written once into a temp dir: 1000 attached-label PDS3
// products (500 left/right pairs, 16-bit MSB) and a traverse.json of 1000 stereo frames (2000
// 8-bit PNGs). Each iteration ingests into a fresh on-disk store. Prints the medians and the ratio,
// per ingest and per image, measured in the same run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "io/synthetic_pds.h"
#include "pipeline/ingest.h"
#include "pipeline/pds_ingest.h"
#include "store/store.h"

namespace {

namespace fs = std::filesystem;
using namespace rovernav;

constexpr int kProducts = 1000;
constexpr int kManifestFrames = 1000;
constexpr int kSize = 64;

fs::path BenchDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("rovernav-ingest-bench-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

const fs::path& PdsProducts() {
  static const fs::path dir = [] {
    const fs::path d = BenchDir() / "pds";
    fs::create_directories(d);
    for (int i = 0; i < kProducts; ++i) {
      testing::SyntheticProduct p;
      p.width = p.height = kSize;
      const bool left = i % 2 == 0;
      p.instrument = left ? "NAV_LEFT_B" : "NAV_RIGHT_B";
      p.frame_id = left ? "LEFT" : "RIGHT";
      p.sclk = std::to_string(600000000 + 10 * (i / 2)) + (left ? ".100" : ".300");
      p.seed = static_cast<unsigned>(i);
      char name[64];
      std::snprintf(name, sizeof name, "N%cB_%06d.IMG", left ? 'L' : 'R', i / 2);
      testing::WriteSyntheticPds3(d / name, p);
    }
    return d;
  }();
  return dir;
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
    rig.left = rig.right = PinholeIntrinsics{};
    for (PinholeIntrinsics* k : {&rig.left, &rig.right}) {
      k->width = k->height = kSize;
      k->fx = k->fy = 50.0;
      k->cx = k->cy = 31.5;
    }
    rig.T_right_left = MakeRigid({-0.12, 0, 0}, Eigen::Quaterniond::Identity());
    m.rigs.push_back(rig);
    cv::Mat image(kSize, kSize, CV_8UC1);
    for (int i = 0; i < kManifestFrames; ++i) {
      io::ManifestFrame frame;
      frame.rig = "locam";
      frame.sol = 1;
      frame.timestamp_s = i;
      char left[64], right[64];
      std::snprintf(left, sizeof left, "locam/%06d_L.png", i);
      std::snprintf(right, sizeof right, "locam/%06d_R.png", i);
      cv::randu(image, 0, 255);
      cv::imwrite((m.directory / left).string(), image);
      cv::randu(image, 0, 255);
      cv::imwrite((m.directory / right).string(), image);
      frame.left_path = left;
      frame.right_path = right;
      m.frames.push_back(frame);
    }
    return m;
  }();
  return manifest;
}

std::string FreshStore() {
  const std::string path = (BenchDir() / "store.sqlite").string();
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix);
  return path;
}

void BM_IngestPdsProducts1000(benchmark::State& state) {
  const fs::path& products = PdsProducts();
  pipeline::PdsIngestOptions options;
  options.show_progress = false;
  for (auto _ : state) {
    state.PauseTiming();
    const std::string path = FreshStore();
    state.ResumeTiming();
    store::Store store(path);
    const auto summary = pipeline::IngestMissionProducts(store, {products}, options);
    if (summary.products != kProducts) state.SkipWithError("not every product was ingested");
  }
  state.counters["images"] = kProducts;
}
BENCHMARK(BM_IngestPdsProducts1000)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true)->Unit(benchmark::kMillisecond);

void BM_IngestManifestFrames1000(benchmark::State& state) {
  const io::TraverseManifest& manifest = Manifest();
  pipeline::IngestOptions options;
  options.show_progress = false;
  for (auto _ : state) {
    state.PauseTiming();
    const std::string path = FreshStore();
    state.ResumeTiming();
    store::Store store(path);
    const auto summary = pipeline::IngestManifest(store, manifest, options);
    if (summary.frames_added != kManifestFrames) state.SkipWithError("not every frame was ingested");
  }
  state.counters["images"] = 2 * kManifestFrames;
}
BENCHMARK(BM_IngestManifestFrames1000)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true)->Unit(benchmark::kMillisecond);

class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median")
        median_s[run.run_name.function_name] = run.GetAdjustedRealTime() * 1e-3;  // milliseconds
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> median_s;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  PdsProducts();  // written before timing starts
  Manifest();
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double pds = reporter.median_s["BM_IngestPdsProducts1000"];
  const double manifest = reporter.median_s["BM_IngestManifestFrames1000"];
  if (pds > 0 && manifest > 0) {
    std::printf("median ingest: %d PDS products %.3f s, %d manifest frames %.3f s: manifest/pds = %.2f "
                "(target >= 1)\n",
                kProducts, pds, kManifestFrames, manifest, manifest / pds);
    std::printf("per image: PDS %.1f us, manifest PNG %.1f us: ratio %.2f\n", pds / kProducts * 1e6,
                manifest / (2 * kManifestFrames) * 1e6, (manifest / (2 * kManifestFrames)) / (pds / kProducts));
  }
  fs::remove_all(BenchDir());
  benchmark::Shutdown();
  return 0;
}
