#include "pipeline/replay_stage.h"

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "fpga_model/partition.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {
namespace {

std::int64_t Get(const store::WorkloadCounters& counters, const char* name) {
  auto it = counters.find(name);
  return it == counters.end() ? 0 : it->second;
}

fpga::Workload LocalizationWorkload(const store::WorkloadCounters& c) {
  fpga::Workload w;
  w.mode = fpga::Mode::kLocalization;
  w.image_width = static_cast<int>(Get(c, "image_width"));
  w.image_height = static_cast<int>(Get(c, "image_height"));
  w.images = 2;
  w.pixels_convolved = Get(c, "pixels_convolved");
  w.corners_before_selection = Get(c, "corners_detected");
  w.corners_after_selection = Get(c, "corners_selected");
  w.descriptors = Get(c, "descriptors_computed");
  w.pairs_per_matching_step = {Get(c, "pairs_compared_stereo"), Get(c, "pairs_compared_temporal_left"),
                               Get(c, "pairs_compared_temporal_right")};
  w.ransac_iterations = Get(c, "ransac_iterations");
  w.triangulated_points = Get(c, "triangulated_points");
  return w;
}

fpga::Workload MappingWorkload(const store::WorkloadCounters& c) {
  fpga::Workload w;
  w.mode = fpga::Mode::kMapping;
  w.image_width = static_cast<int>(Get(c, "image_width"));
  w.image_height = static_cast<int>(Get(c, "image_height"));
  w.images = 2;
  w.pairs = 1;
  w.pixel_planes = Get(c, "pixel_planes");
  w.window_px = static_cast<int>(Get(c, "window_px"));
  w.pyramid_level = static_cast<int>(Get(c, "pyramid_level"));
  return w;
}

fpga::Workload HazardWorkload(const store::WorkloadCounters& c) {
  fpga::Workload w;
  w.mode = fpga::Mode::kHazard;
  w.image_width = static_cast<int>(Get(c, "image_width"));
  w.image_height = static_cast<int>(Get(c, "image_height"));
  w.images = 2;
  w.pixels_filtered = Get(c, "pixels_filtered");
  w.boxes = Get(c, "boxes");
  w.template_match_area = Get(c, "template_match_ops");  // Eq. 2 products, costed as window terms
  w.fast_corners = Get(c, "fast_corners");
  w.descriptors = Get(c, "descriptors");
  w.pairs_compared = Get(c, "pairs_compared");
  w.disparity_ops = Get(c, "disparity_ops");
  if (const std::int64_t window = Get(c, "disparity_window_px"); window > 0) w.disparity_window_px = static_cast<int>(window);
  return w;
}

}  // namespace

std::vector<fpga::Workload> SolWorkloads(store::Store& store, const std::string& traverse_name, int sol,
                                         std::vector<std::int64_t>* frame_ids) {
  const store::TraverseRecord traverse = store.ResolveTraverse(traverse_name);
  std::vector<fpga::Workload> workloads;
  for (const store::FrameInfo& frame : store.ListFrames(traverse.id)) {
    if (frame.sol != sol) continue;
    for (const std::string stage : {"vo", "map", "hazard"}) {
      const store::WorkloadCounters counters = store::GetWorkloadCounters(store, frame.id, stage);
      if (counters.empty()) continue;
      workloads.push_back(stage == "vo"    ? LocalizationWorkload(counters)
                          : stage == "map" ? MappingWorkload(counters)
                                           : HazardWorkload(counters));
      if (frame_ids) frame_ids->push_back(frame.id.value);
    }
  }
  if (workloads.empty()) {
    throw InputError(store.db().path() + ": sol " + std::to_string(sol) + " of traverse '" + traverse.name +
                     "' has no stored workload counters; run rovernav vo, map or hazard first");
  }
  return workloads;
}

SolReplay ReplaySol(store::Store& store, const SolReplayOptions& options) {
  SolReplay replay;
  const std::vector<fpga::Workload> workloads = SolWorkloads(store, options.traverse, options.sol, &replay.frame_ids);
  const fpga::Target target = fpga::Target::FromName(options.target);
  const fpga::Partition partition =
      options.partition_path.empty() ? fpga::Partition::Figure3() : fpga::Partition::Load(options.partition_path);
  replay.steps = fpga::ReplaySteps(workloads, target, partition, fpga::Budget{});
  replay.summary = fpga::Summarize(replay.steps);
  if (!options.png_path.empty()) fpga::WriteReplayPng(replay.steps, options.png_path);

  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const nlohmann::json summary_json = fpga::ToJson(replay.summary);
  store::Transaction transaction(store.db());
  {
    auto s = store.db().Cached(
        "INSERT INTO replay_runs (traverse_id, sol, target, partition_json, steps, max_step_s, p95_step_s, "
        "over_budget, dominant_stage) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    s->Bind(1, traverse.id.value).Bind(2, options.sol).Bind(3, options.target);
    s->Bind(4, options.partition_path.empty() ? std::string("figure3") : options.partition_path);
    s->Bind(5, replay.summary.steps).Bind(6, replay.summary.max_step_s).Bind(7, replay.summary.p95_step_s);
    s->Bind(8, replay.summary.over_budget).Bind(9, summary_json.value("dominant_stage", std::string("")));
    s->Run();
  }
  replay.replay_id = store.db().LastInsertRowId();
  for (std::size_t i = 0; i < replay.steps.size(); ++i) {
    const nlohmann::json step = fpga::ToJson(replay.steps[i]);
    auto s = store.db().Cached(
        "INSERT INTO replay_steps (replay_id, frame_id, mode, step_s, budget_s, over_budget, stages_json) "
        "VALUES (?, ?, ?, ?, ?, ?, ?)");
    s->Bind(1, replay.replay_id).Bind(2, replay.frame_ids[i]).Bind(3, fpga::ModeName(workloads[i].mode));
    s->Bind(4, replay.steps[i].prediction.step_s).Bind(5, replay.steps[i].budget_s);
    s->Bind(6, replay.steps[i].over_budget ? 1 : 0).Bind(7, step.value("stages", nlohmann::json::object()).dump());
    s->Run();
  }
  transaction.Commit();
  return replay;
}

}  // namespace rovernav::pipeline
