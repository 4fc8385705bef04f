// rovernav replay: the onboard timing emulator (fpga_model/, docs/fpga_model.md). Predicts the
// LEON3 + FPGA time of the paper's workload, of stored or given workloads, or sweeps a parameter.
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "core/error.h"
#include "fpga_model/predict.h"
#include "fpga_model/replay.h"
#include "papers.h"
#include "pipeline/replay_stage.h"

namespace rovernav::cli {

namespace {

struct ReplayOptions {
  std::string workload;          // --workload paper
  std::string workloads_path;    // --workloads FILE (JSON array of workload objects)
  std::string sweep;             // --sweep NAME=FROM:TO:STEP
  std::string mode = "localization";
  std::string target = "v5qv";
  std::string partition_path;
  std::string png_path;
  double clock_mhz = 0, link_mbps = 0, cpu_mips = 0;  // 0 keeps the target's value
  bool json = false;
  bool strict = false;
  int sol = -1;                  // --sol N: replay the stored workload counters of that sol
  std::string traverse;          // with --sol
};

fpga::PaperCase PaperCaseOf(const std::string& mode) {
  if (mode == "mapping") return fpga::PaperCase::kMapping;
  if (mode == "localization-anms") return fpga::PaperCase::kLocalizationAnms;
  return fpga::PaperCase::kLocalization;
}

void PrintJson(const nlohmann::json& j) { std::printf("%s\n", j.dump(2).c_str()); }

std::string Percent(double used, double available) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f%%", available > 0 ? 100.0 * used / available : 0.0);
  return buf;
}

int RunPaper(const ReplayOptions& o, const fpga::Target& target, const fpga::Partition& partition) {
  const fpga::Workload workload = fpga::Workload::Paper(PaperCaseOf(o.mode));
  const fpga::Prediction p = fpga::Predict(workload, target, partition);
  const fpga::ResourceReport r = fpga::Resources(target, partition);
  if (o.json) {
    nlohmann::json j = fpga::ToJson(p);
    j["workload"] = "paper";
    j["paper_case"] = o.mode;
    j["target"] = target.name;
    j["partition"] = partition.name;
    j["resources"] = fpga::ToJson(r);
    PrintJson(j);
    return 0;
  }
  std::printf("paper %s workload on %s (partition %s)\n", o.mode.c_str(), target.name.c_str(), partition.name.c_str());
  for (int s = 0; s < fpga::kStageCount; ++s)
    if (p.stages.present[s])
      std::printf("  %-15s %10.4f\n", (std::string(fpga::StageName(static_cast<fpga::Stage>(s))) + "_s").c_str(),
                  p.stages.seconds[s]);
  std::printf("  %-15s %10.4f   fps %.2f\n", "step_s", p.step_s, p.fps);
  if (r.devices.empty()) {
    std::printf("  resources: no FPGA\n");
  }
  for (const fpga::DeviceUsage& u : r.devices)
    std::printf("  %-12s LUT6 %6.0f / %6.0f (%s)  RAMB18 %4.0f / %4.0f (%s)  %s\n", u.device.c_str(), u.lut6_used,
                u.lut6_available, Percent(u.lut6_used, u.lut6_available).c_str(), u.ramb18_used, u.ramb18_available,
                Percent(u.ramb18_used, u.ramb18_available).c_str(), u.fits ? "fits" : "DOES NOT FIT");
  return 0;
}

int RunSweep(const ReplayOptions& o, const fpga::Target& target, const fpga::Partition& partition) {
  const fpga::SweepSpec spec = fpga::SweepSpec::Parse(o.sweep);
  const fpga::Workload base = fpga::Workload::Paper(PaperCaseOf(o.mode));
  const std::vector<fpga::SweepPoint> points = fpga::SweepBudget(base, target, partition, fpga::Budget{}, spec);
  if (o.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const fpga::SweepPoint& pt : points)
      rows.push_back({{spec.name, pt.value}, {"step_s", pt.prediction.step_s}, {"fps", pt.prediction.fps},
                      {"budget_s", pt.budget_s}, {"margin_s", pt.margin_s},
                      {"stages", fpga::StagesJson(pt.prediction.stages)}});
    PrintJson({{"parameter", spec.name}, {"target", target.name}, {"mode", o.mode}, {"points", rows}});
    return 0;
  }
  std::printf("%-10s %10s %10s %10s %8s\n", spec.name.c_str(), "step_s", "budget_s", "margin_s", "margin");
  for (const fpga::SweepPoint& pt : points)
    std::printf("%-10g %10.4f %10.2f %10.4f %7.0f%%\n", pt.value, pt.prediction.step_s, pt.budget_s, pt.margin_s,
                100.0 * pt.margin_s / pt.budget_s);
  return 0;
}

int RunWorkloads(const ReplayOptions& o, const fpga::Target& target, const fpga::Partition& partition) {
  std::ifstream in(o.workloads_path);
  if (!in) throw InputError(o.workloads_path + ": cannot open workloads file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(o.workloads_path + ": not valid JSON: " + e.what());
  }
  if (!j.is_array()) throw InputError(o.workloads_path + ": expected a JSON array of workloads");
  std::vector<fpga::Workload> workloads;
  for (size_t i = 0; i < j.size(); ++i)
    workloads.push_back(fpga::WorkloadFromJson(j[i], o.workloads_path + " [" + std::to_string(i) + "]"));
  const auto steps = fpga::ReplaySteps(workloads, target, partition, fpga::Budget{});
  const fpga::ReplaySummary summary = fpga::Summarize(steps);
  if (!o.png_path.empty()) fpga::WriteReplayPng(steps, o.png_path);
  if (o.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& step : steps) rows.push_back(fpga::ToJson(step));
    PrintJson({{"target", target.name}, {"partition", partition.name}, {"summary", fpga::ToJson(summary)},
               {"steps", rows}});
  } else {
    std::printf("%s\n", summary.BriefReport().c_str());
  }
  return o.strict && summary.over_budget > 0 ? 1 : 0;
}

int RunSol(const ReplayOptions& o, const GlobalOptions& global) {
  store::Store store(global.store_path);
  pipeline::SolReplayOptions options;
  options.traverse = o.traverse;
  options.sol = o.sol;
  options.target = o.target;
  options.partition_path = o.partition_path;
  options.png_path = o.png_path;
  const pipeline::SolReplay replay = pipeline::ReplaySol(store, options);
  if (o.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t i = 0; i < replay.steps.size(); ++i) {
      nlohmann::json row = fpga::ToJson(replay.steps[i]);
      row["frame_id"] = replay.frame_ids[i];
      rows.push_back(std::move(row));
    }
    PrintJson({{"replay_id", replay.replay_id}, {"sol", o.sol}, {"target", o.target},
               {"summary", fpga::ToJson(replay.summary)}, {"steps", rows}});
  } else {
    std::printf("sol %d on %s (replay %lld stored): %s\n", o.sol, o.target.c_str(),
                static_cast<long long>(replay.replay_id), replay.summary.BriefReport().c_str());
  }
  return o.strict && replay.summary.over_budget > 0 ? 1 : 0;
}

}  // namespace

Command RegisterReplayCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* app = root.add_subcommand("replay", "Predict onboard LEON3 + FPGA timing (" + kSpartanPaper + ", sections 4-5)");
  auto* workload = app->add_option("--workload", o->workload, "Replay a built-in workload: paper")
                       ->check(CLI::IsMember({"paper"}));
  auto* workloads = app->add_option("--workloads", o->workloads_path, "Replay a JSON array of workload objects")
                        ->check(CLI::ExistingFile);
  auto* sweep = app->add_option("--sweep", o->sweep, "NAME=FROM:TO:STEP, NAME in features, planes, clock_mhz, link_mbps");
  auto* sol = app->add_option("--sol", o->sol, "Replay every stored step of this sol (rovernav vo / map counters)");
  app->add_option("--traverse", o->traverse, "With --sol: traverse name (default: the store's only traverse)");
  workload->excludes(workloads)->excludes(sweep)->excludes(sol);
  workloads->excludes(sweep)->excludes(sol);
  sweep->excludes(sol);
  app->add_option("--mode", o->mode, "Paper workload: localization, localization-anms or mapping")
      ->check(CLI::IsMember({"localization", "localization-anms", "mapping"}));
  app->add_option("--target", o->target, "v5qv, haps, zynq7020 or leon3")
      ->check(CLI::IsMember(fpga::Target::Names()));
  app->add_option("--partition", o->partition_path, "Partition JSON (default: the paper's Figure 3)");
  app->add_option("--clock-mhz", o->clock_mhz, "Override the FPGA clock")->check(CLI::PositiveNumber);
  app->add_option("--link-mbps", o->link_mbps, "Override the CPU-FPGA link rate")->check(CLI::PositiveNumber);
  app->add_option("--cpu-mips", o->cpu_mips, "Override the CPU rate")->check(CLI::PositiveNumber);
  app->add_option("--png", o->png_path, "With --workloads or --sol: write a PNG of each step's time against its budget (log axis)");
  app->add_flag("--json", o->json, "Print one JSON object");
  app->add_flag("--strict", o->strict, "With --workloads or --sol: exit 1 when any step is over budget");
  app->callback([app, workload, workloads, sweep, sol] {
    if (workload->count() + workloads->count() + sweep->count() + sol->count() == 0)
      throw CLI::RequiredError(app->get_name() + ": one of --workload, --workloads, --sweep or --sol");
  });
  return {app, [o, &global] {
            if (o->sol >= 0) return RunSol(*o, global);
            fpga::Target target = fpga::Target::FromName(o->target);
            if (o->clock_mhz > 0) target.fpga_clock_mhz = target.HasFpga() ? o->clock_mhz : 0.0;
            if (o->link_mbps > 0) target.link_mbps = o->link_mbps;
            if (o->cpu_mips > 0) target.cpu_mips = o->cpu_mips;
            const fpga::Partition partition =
                o->partition_path.empty() ? fpga::Partition::Figure3() : fpga::Partition::Load(o->partition_path);
            if (!o->sweep.empty()) return RunSweep(*o, target, partition);
            if (!o->workloads_path.empty()) return RunWorkloads(*o, target, partition);
            return RunPaper(*o, target, partition);
          }};
}

}  // namespace rovernav::cli
