#pragma once
// `rovernav eval vo|map|hazard|roi|localize` over a store: each function reads what its evaluation
// scores (stored results, frames' truth poses) and hands it to src/eval, which reads the
// simulator's truth folder and scores; the plots are drawn here (pipeline/figures).
#include "eval/hazard_eval.h"
#include "eval/localize_eval.h"
#include "eval/map_eval.h"
#include "eval/roi_eval.h"
#include "eval/vo_eval.h"
#include "store/store.h"

namespace rovernav::pipeline {

// InputError naming the store when fewer than 2 frames of the rig have VO poses or one of them has
// no truth pose.
eval::VoEvaluation EvaluateVisualOdometry(store::Store& store, const eval::VoEvalOptions& options);

// InputError naming the store when no frame of the rig has a depth map; truth errors name the file.
eval::MapEvaluation EvaluateMapping(store::Store& store, const eval::MapEvalOptions& options);

// InputError for bad options, a truth folder that is not this traverse's, or no hazard run.
eval::HazardEvaluation EvaluateHazard(store::Store& store, const eval::HazardEvalOptions& options);

// InputError naming the store when there are neither orbital ROIs nor landmarks.
eval::RoiEvaluation EvaluateRoi(store::Store& store, const eval::RoiEvalOptions& options);

// InputError naming the store when the traverse has no localization run (or not the one asked for).
eval::LocalizeEvaluation EvaluateLocalization(store::Store& store, const eval::LocalizeEvalOptions& options);

// The stored frames of the traverse with a truth pose, checked against truth_dir/truth.json
// (eval::CheckTruthOfTraverse).
void CheckTruthOfTraverse(store::Store& store, const store::TraverseRecord& traverse,
                          const std::filesystem::path& truth_dir);

}  // namespace rovernav::pipeline
