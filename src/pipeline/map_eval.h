#pragma once
// `rovernav eval map`: stored sweep depth maps against the simulator's ground-truth depth
// (truth/truth.json, truth/depth/<rig>/NNNNNN.tif), the metrics of 000's Figure 6.
#include <string>
#include <vector>

#include "store/store.h"

namespace rovernav::pipeline {

struct MapEvaluation {
  int frames = 0;
  double mean_error_m = 0;     // 3D error of points up to max_range_m
  double median_error_m = 0;
  double pct_over_2cm = 0;
  double mean_signed_error_m = 0;  // mean of (range - true range): > 0 too far, a bias when far from 0
  double p90_error_m = 0;          // 90th percentile of the 3D error
  double completeness = 0;     // share of truth pixels within range that have a valid depth
  std::vector<double> bins_m;  // mean error per 0.5 m depth bin up to max_range_m (NaN: empty)
  long long points = 0;
};

struct MapEvalOptions {
  std::string traverse;
  std::string rig = "navcam";
  std::string truth_dir;       // the simulator's truth/ folder
  double max_range_m = 4.0;
};

MapEvaluation EvaluateMapping(store::Store& store, const MapEvalOptions& options);

}  // namespace rovernav::pipeline
