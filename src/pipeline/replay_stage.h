#pragma once
// `rovernav replay --sol N`: every step of a sol, from the workload counters that `rovernav vo`,
// `rovernav map` and `rovernav hazard` stored, through the timing model; results stored as a replay run.
#include <string>
#include <vector>

#include "fpga_model/replay.h"
#include "store/store.h"

namespace rovernav::pipeline {

struct SolReplayOptions {
  std::string traverse;
  int sol = 0;
  std::string target = "v5qv";
  std::string partition_path;  // empty: the paper's Figure 3
  std::string png_path;        // timeline + histogram; empty: none
};

struct SolReplay {
  std::int64_t replay_id = 0;
  std::vector<std::int64_t> frame_ids;           // per step
  std::vector<fpga::StepPrediction> steps;
  fpga::ReplaySummary summary;
};

// The workloads of one sol, in time order: localization steps from 'vo' counters, mapping steps
// from 'map' counters, hazard steps from 'hazard' counters. InputError when the sol has no stored counters.
std::vector<fpga::Workload> SolWorkloads(store::Store& store, const std::string& traverse, int sol,
                                         std::vector<std::int64_t>* frame_ids);

SolReplay ReplaySol(store::Store& store, const SolReplayOptions& options);

}  // namespace rovernav::pipeline
