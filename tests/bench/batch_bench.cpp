// rovernav batch (issue 32 item 4): ingest and vo of a simulated archive of 1000 LocCam frames
// on 10 sols, as one process (`ingest`, then one `vo` over the traverse), as `batch --local 1` and
// `--local 2` and as a Slurm array on a single-node cluster of 2 CPUs that the bench starts itself
// (tests/common/slurm_cluster.h). The batch modes run one plan: an ingest stage from the archive's
// folder and a vo stage after it, both per sol in 2 tasks of 5 sols (a vo task waits for the
// ingest of its sols), 2 processes at a time for --local 2 and Slurm. Wall time of the whole and
// the store's size after it; each repetition starts from an empty store. The medians and the
// ratios against one process are printed last, measured in the same run.
//
// Environment:
//   ROVERNAV_BENCH_STORE   a folder for the SQLite store (default: a temporary folder), a
//                          postgresql:// URL of a database the bench empties before each repetition
//                          (DROP SCHEMA public CASCADE) and sizes with pg_database_size (psql), or
//                          `postgresql`: a throwaway server the bench starts (tests/common/postgres_server.h)
//   ROVERNAV_BENCH_FRAMES  frames (default 1000); ROVERNAV_BENCH_SOLS sols (default 10)
//   ROVERNAV_BENCH_PRESET  the simulator's preset (default tiny: 160x120 LocCam frames; rocky has
//                          the LocCam's 512x384, whose VO work per frame is a real task's)
//   ROVERNAV_BENCH_TASKS   tasks per stage in the batch modes (default 2)
//   ROVERNAV_BENCH_INGEST  `process`: the batch modes ingest as one process and run a plan of vo only
// Run: build-bench/tests/bench/batch_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/postgres_server.h"
#include "common/slurm_cluster.h"
#include "core/file_util.h"

namespace {

namespace fs = std::filesystem;
using rovernav::ShellQuoted;

const std::string kBinary = ROVERNAV_BINARY;

int EnvInt(const char* name, int fallback) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::atoi(value) : fallback;
}

fs::path BenchDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("rovernav-batch-bench-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string Output(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  pclose(pipe);
  return out;
}

bool Run(const std::string& command) {
  const std::string full = command + " >>" + ShellQuoted((BenchDir() / "commands.log").string()) + " 2>&1";
  return std::system(full.c_str()) == 0;
}

bool IsUrl(const std::string& s) { return s.find("://") != std::string::npos; }

// The store: ROVERNAV_BENCH_STORE's URL, a database of the bench's own server, or bench.sqlite in
// its folder.
std::string StoreUrl() {
  const char* env = std::getenv("ROVERNAV_BENCH_STORE");
  const std::string given = env != nullptr ? env : "";
  if (IsUrl(given)) return given;
  if (given == "postgresql") {
    static std::unique_ptr<rovernav::testing::PostgresServer> server;
    static std::string url;
    if (!server) {
      server = std::make_unique<rovernav::testing::PostgresServer>();
      if (!server->available()) {
        std::fprintf(stderr, "batch_bench: no PostgreSQL server (%s)\n", server->missing().c_str());
        std::exit(1);
      }
      url = server->CreateDatabase("bench");
    }
    return url;
  }
  const fs::path folder = given.empty() ? BenchDir() : fs::absolute(given);
  fs::create_directories(folder);
  return (folder / "bench.sqlite").string();
}

void ResetStore(const std::string& store) {
  if (IsUrl(store)) {
    Run("psql " + ShellQuoted(store) + " -qc 'DROP SCHEMA IF EXISTS public CASCADE; CREATE SCHEMA public'");
    return;
  }
  for (const char* suffix : {"", "-wal", "-shm", "-lock"}) fs::remove(store + suffix);
}

double StoreMegabytes(const std::string& store) {
  double bytes = 0;
  if (IsUrl(store)) {
    bytes = std::atof(
        Output("psql " + ShellQuoted(store) + " -Atc 'SELECT pg_database_size(current_database())'").c_str());
  } else {
    for (const char* suffix : {"", "-wal"})
      if (fs::exists(store + suffix)) bytes += static_cast<double>(fs::file_size(store + suffix));
  }
  return bytes / 1e6;
}

std::string Preset() {
  const char* env = std::getenv("ROVERNAV_BENCH_PRESET");
  return env != nullptr && *env != 0 ? env : "tiny";
}

// The archive, simulated once: LocCam frames 0.1 m apart, frames/sols per sol.
const fs::path& Archive() {
  static const fs::path dir = [] {
    const int frames = EnvInt("ROVERNAV_BENCH_FRAMES", 1000), sols = EnvInt("ROVERNAV_BENCH_SOLS", 10);
    const fs::path d = BenchDir() / "archive";
    const double spacing_m = 0.1;
    const std::string command =
        kBinary + " simulate --preset " + Preset() + " --seed 1 --no-orbital --no-navcam --no-depth" +
        " --frame-spacing-m 0.1 --length-m " + std::to_string((frames - 0.5) * spacing_m) +
        " --frames-per-sol " + std::to_string((frames + sols - 1) / sols) + " --out " + ShellQuoted(d.string());
    if (!Run(command))
      std::fprintf(stderr, "batch_bench: simulate failed (%s)\n", (BenchDir() / "commands.log").c_str());
    return d;
  }();
  return dir;
}

// ROVERNAV_BENCH_INGEST=process: the batch modes ingest as one process first, and their plan is vo
// only (the part after ingest is then timed on its own too).
bool IngestInPlan() {
  const char* env = std::getenv("ROVERNAV_BENCH_INGEST");
  return env == nullptr || std::string(env) != "process";
}

// The batch modes' plan: ingest from the archive's folder and vo after it, both per sol, in
// ROVERNAV_BENCH_TASKS tasks each (default 2, one per core), consecutive sols grouped; a vo task
// waits for the ingest task of its sols only.
fs::path WritePlan(const std::string& store, const fs::path& archive) {
  const fs::path plan = BenchDir() / "plan.json";
  fs::remove_all(plan.string() + ".d");
  const int sols = EnvInt("ROVERNAV_BENCH_SOLS", 10), tasks = std::max(1, EnvInt("ROVERNAV_BENCH_TASKS", 2));
  const std::string per_task = std::to_string((sols + tasks - 1) / tasks);
  std::ofstream out(plan);
  out << "{\"store\": \"" << store << "\", \"stages\": [";
  if (IngestInPlan())
    out << "{\"stage\": \"ingest\", \"from\": [\"" << (archive / "traverse").string()
        << "\"], \"per\": \"sol\", \"sols_per_task\": " << per_task << "}, ";
  out << "{\"stage\": \"vo\", \"per\": \"sol\", \"sols_per_task\": " << per_task
      << (IngestInPlan() ? ", \"after\": [\"ingest\"]" : "") << "}]}\n";
  return plan;
}

std::unique_ptr<rovernav::testing::SlurmCluster>
    g_cluster;  // started by the first Slurm run, stopped by main

rovernav::testing::SlurmCluster* Cluster() {
  if (!g_cluster) {
    g_cluster = std::make_unique<rovernav::testing::SlurmCluster>(BenchDir() / "slurm");
    if (!g_cluster->up()) std::fprintf(stderr, "batch_bench: %s\n", g_cluster->error().c_str());
  }
  return g_cluster->up() ? g_cluster.get() : nullptr;
}

std::map<std::string, std::vector<double>>& Seconds() {
  static std::map<std::string, std::vector<double>> seconds;
  return seconds;
}

// One process's ingest (the batch modes ingest inside their plan, unless ROVERNAV_BENCH_INGEST=process).
std::vector<double>& IngestSeconds() {
  static std::vector<double> seconds;
  return seconds;
}

// The part after a one-process ingest, per mode.
std::map<std::string, std::vector<double>>& AfterIngestSeconds() {
  static std::map<std::string, std::vector<double>> seconds;
  return seconds;
}

enum class Mode { kOneProcess, kLocal1, kLocal2, kSlurm };

void BM_IngestAndVo(benchmark::State& state, Mode mode) {
  const std::string store = StoreUrl();
  const fs::path archive = Archive();
  if (mode == Mode::kSlurm && !rovernav::testing::SlurmCluster::Missing().empty()) {
    state.SkipWithError(rovernav::testing::SlurmCluster::Missing().c_str());
    return;
  }
  if (mode == Mode::kSlurm && Cluster() == nullptr) {
    state.SkipWithError("the single-node Slurm cluster did not start");
    return;
  }
  double megabytes = 0;
  for (auto _ : state) {
    ResetStore(store);
    const fs::path plan = WritePlan(store, archive);
    const auto start = std::chrono::steady_clock::now();
    bool ok = true;
    double ingest_s = 0;
    if (mode == Mode::kOneProcess || !IngestInPlan()) {
      ok = Run(kBinary + " --store " + ShellQuoted(store) + " ingest " + ShellQuoted((archive / "traverse").string()));
      ingest_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    if (mode == Mode::kOneProcess) {
      ok = ok && Run(kBinary + " --store " + ShellQuoted(store) + " vo");
    } else if (mode == Mode::kLocal1 || mode == Mode::kLocal2) {
      ok = ok && Run(kBinary + " batch " + ShellQuoted(plan.string()) +
                     (mode == Mode::kLocal1 ? " --local 1" : " --local 2"));
    } else {
      ok = ok && Run(kBinary + " batch " + ShellQuoted(plan.string())) && Cluster()->WaitForEmptyQueue(3600);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Slurm: that every task succeeded is checked after the clock stops, as --local's exit code
    // says it before.
    if (mode == Mode::kSlurm)
      ok = ok && Output(kBinary + " batch --status " + ShellQuoted(plan.string())).find(" 0 failed, 0 to do") !=
                     std::string::npos;
    if (!ok) {
      state.SkipWithError(("a command failed; see " + (BenchDir() / "commands.log").string()).c_str());
      break;
    }
    state.SetIterationTime(seconds);
    megabytes = StoreMegabytes(store);
    const char* name = mode == Mode::kOneProcess ? "1 process"
                       : mode == Mode::kLocal1   ? "--local 1"
                       : mode == Mode::kLocal2   ? "--local 2"
                                                 : "slurm array";
    Seconds()[name].push_back(seconds);
    if (ingest_s > 0) AfterIngestSeconds()[name].push_back(seconds - ingest_s);
    if (mode == Mode::kOneProcess) IngestSeconds().push_back(ingest_s);
  }
  state.counters["store_MB"] = megabytes;
  state.SetLabel(IsUrl(store) ? "postgresql" : "sqlite");
}

BENCHMARK_CAPTURE(BM_IngestAndVo, one_process, Mode::kOneProcess)
    ->UseManualTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_IngestAndVo, local_1, Mode::kLocal1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_IngestAndVo, local_2, Mode::kLocal2)
    ->UseManualTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_IngestAndVo, slurm_array, Mode::kSlurm)
    ->UseManualTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const double one = Median(Seconds()["1 process"]);
  std::printf("\nbatch_bench: store %s, %d %s frames on %d sols\n", StoreUrl().c_str(),
              EnvInt("ROVERNAV_BENCH_FRAMES", 1000), Preset().c_str(), EnvInt("ROVERNAV_BENCH_SOLS", 10));
  std::printf("  1 process: ingest %.1f s of it (median)\n", Median(IngestSeconds()));
  const double one_after = Median(AfterIngestSeconds()["1 process"]);
  for (const auto& [mode, seconds] : Seconds()) {
    const double median = Median(seconds);
    std::printf("  %-12s median %.1f s over %zu runs; speed-up over 1 process %.2fx", mode.c_str(), median,
                seconds.size(), median > 0 && one > 0 ? one / median : 0.0);
    const double after = Median(AfterIngestSeconds()[mode]);
    if (!IngestInPlan() && after > 0)
      std::printf("; vo part %.1f s, %.2fx", after, one_after > 0 ? one_after / after : 0.0);
    std::printf("\n");
  }
  std::printf("  (%s)\n", IngestInPlan() ? "batch modes: ingest and vo tasks in one plan"
                                          : "batch modes: ingest as one process, then a plan of vo tasks");
  g_cluster.reset();
  fs::remove_all(BenchDir());
  return 0;
}
