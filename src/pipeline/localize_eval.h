#pragma once
// `rovernav eval localize`: a stored localization run against the frames' ground-truth poses
// (frames.truth_*): horizontal errors over all keyframes, the same for VO alone (anchored on the
// true first keyframe), and a top-view PNG over the orthoimage.
#include <cstdint>
#include <optional>
#include <string>

#include "store/store.h"

namespace rovernav::pipeline {

struct LocalizeEvaluation {
  std::int64_t run_id = 0;
  std::string decision, reason;
  int keyframes = 0;
  double rms_error_m = NAN, max_error_m = NAN, final_error_m = NAN;  // NaN when not localized
  double vo_only_rms_error_m = NAN, vo_only_final_error_m = NAN;
  int ties = 0;
  double solve_s = 0;
  std::string plot_note;  // what the plot shows or why it has no orthoimage behind it
};

struct LocalizeEvalOptions {
  std::string traverse;
  std::optional<std::int64_t> run_id;  // default: the traverse's latest run
  std::string plot_path;               // top-view PNG; empty: none
};

LocalizeEvaluation EvaluateLocalization(store::Store& store, const LocalizeEvalOptions& options);

}  // namespace rovernav::pipeline
