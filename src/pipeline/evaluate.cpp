#include "pipeline/evaluate.h"

#include <algorithm>
#include <map>

#include "core/error.h"
#include "eval/sim_truth.h"
#include "eval/truth_depth.h"
#include "pipeline/figures.h"
#include "pipeline/hazard_stage.h"
#include "pipeline/localize_geo.h"
#include "pipeline/localize_stage.h"
#include "sim/truth_layout.h"
#include "store/hazard_table.h"
#include "store/localize_table.h"
#include "store/map_table.h"
#include "store/roi_table.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {
namespace fs = std::filesystem;
namespace {

// Top view: truth wide underneath, the wheel odometry dashed over it, VO on top; axes fitted to
// the track with equal scales and a scale bar (pipeline/figures).
void PlotVoTopView(const std::string& path, const std::vector<Rigid3d>& truth, const std::vector<Rigid3d>& vo,
                   const std::vector<Rigid3d>& wheel) {
  TrajectoryTracks tracks;
  for (const Rigid3d& T : truth) tracks.truth.push_back(T.translation().head<2>());
  for (const Rigid3d& T : vo) tracks.vo.push_back(T.translation().head<2>());
  for (const Rigid3d& T : wheel) tracks.prior.push_back(T.translation().head<2>());
  TrajectoryFigureOptions options;
  options.title = "Visual odometry against the truth (top view)";
  TrajectoryFigure(tracks, options).Save(path);
}

// Top view over the orthoimage crop around the traverse (pipeline/figures): truth, VO alone,
// and, only when the run localized, the localized track with its 3-sigma ellipses.
std::string PlotLocalizationTopView(const std::string& path, const GeoContext& geo, const store::TileRecord& tile,
                                    const store::LocalizationRunRecord& run, const eval::LocalizationTracks& t) {
  TrajectoryTracks tracks;
  for (const auto& p : t.truth) tracks.truth.push_back(p.head<2>());
  for (const auto& p : t.vo) tracks.vo.push_back(p.head<2>());
  for (const auto& p : t.localized) tracks.localized.push_back(p.head<2>());
  for (const auto& c : t.covariance) tracks.localized_covariance.push_back(c.topLeftCorner<2, 2>());
  tracks.vo_label = "VO alone (from the true start)";
  TrajectoryFigureOptions options;
  options.title = "Localization run " + std::to_string(run.run_id) + " on tile " + std::to_string(tile.id.value) + ": " +
                  (run.decision == "localized" ? "localized" : "not localized");
  if (run.decision != "localized") options.note = "not localized: " + run.reason;
  std::string why;
  options.underlay = TileUnderlay(geo, tile, TrackBounds(tracks, 2.0), 1000, &why);
  TrajectoryFigure(tracks, options).Save(path);
  return options.underlay ? "over the orthoimage" : why;
}

double LooAccuracyOf(store::Store& store, const std::optional<std::int64_t>& model_id) {
  if (model_id && *model_id > 0)
    if (auto m = store::FindRoiModelById(store, *model_id)) return m->loo_accuracy;
  return -1;
}

// The tile whose ROIs `eval roi` scores; nullopt when no tile has ROIs and none was asked for.
std::optional<eval::OrbitalRoiInput> ReadOrbitalRois(store::Store& store, const eval::RoiEvalOptions& options) {
  eval::OrbitalRoiInput input;
  if (options.tile_id >= 0) {
    try {
      input.tile = store.GetTile(store::TileId{options.tile_id});
    } catch (const NotFoundError&) {
      throw InputError(store.db().path() + ": no orbital tile " + std::to_string(options.tile_id));
    }
  } else {
    int with_rois = 0;
    for (const store::TileRecord& t : store.ListTiles())
      if (t.kind == "image" && !store::ListOrbitalRois(store, t.id).empty()) {
        input.tile = t;
        ++with_rois;
      }
    if (with_rois == 0) return std::nullopt;
    if (with_rois > 1) throw InputError(store.db().path() + ": several tiles have ROIs; choose one with --tile");
  }
  input.rois = store::ListOrbitalRois(store, input.tile.id);
  if (input.rois.empty())
    throw InputError(store.db().path() + ": tile " + std::to_string(input.tile.id.value) + " has no ROIs; run rovernav roi --tile first");
  input.loo_accuracy = LooAccuracyOf(store, input.rois.front().model_id);
  return input;
}

// The traverse's landmarks and rover ROIs; nullopt when the store has several traverses and none
// was named, or no frame has ROIs.
std::optional<eval::RoverRoiInput> ReadRoverRois(store::Store& store, const eval::RoiEvalOptions& options) {
  if (options.traverse.empty() && store.ListTraverses().size() != 1) return std::nullopt;
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const std::vector<store::FrameInfo> frames = store.ListFrames(traverse.id);
  std::vector<std::vector<store::RoverRoiRecord>> rois;
  std::optional<std::int64_t> model_id;
  for (const store::FrameInfo& f : frames) {
    rois.push_back(store::ListRoverRois(store, f.id));
    if (!model_id && !rois.back().empty()) model_id = rois.back().front().model_id;
  }
  if (std::all_of(rois.begin(), rois.end(), [](const auto& r) { return r.empty(); }))
    return std::nullopt;
  eval::RoverRoiInput input;
  input.landmarks = store::ListLandmarks(store, traverse.id);
  std::map<std::int64_t, std::string> rig_names;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const store::FrameInfo& f = frames[i];
    if (!f.T_site_body_truth) throw InputError(store.db().path() + ": frame " + std::to_string(f.id.value) + " has no truth pose");
    if (!rig_names.count(f.rig_id.value)) rig_names[f.rig_id.value] = store.GetRig(f.rig_id).rig.name;
    input.frames.push_back({rig_names[f.rig_id.value], f.timestamp_s, f.T_site_body_truth->translation().head<2>(),
                            std::move(rois[i])});
  }
  input.loo_accuracy = LooAccuracyOf(store, model_id);
  return input;
}

}  // namespace

void CheckTruthOfTraverse(store::Store& store, const store::TraverseRecord& traverse, const fs::path& truth_dir) {
  std::vector<eval::FrameTruthPosition> frames;
  std::map<std::int64_t, std::string> rig_names;
  for (const store::FrameInfo& f : store.ListFrames(traverse.id)) {
    if (!f.T_site_body_truth) continue;
    if (!rig_names.count(f.rig_id.value)) rig_names[f.rig_id.value] = store.GetRig(f.rig_id).rig.name;
    frames.push_back({rig_names[f.rig_id.value], f.timestamp_s, f.T_site_body_truth->translation()});
  }
  eval::CheckTruthOfTraverse(truth_dir, traverse.name, frames);
}

eval::VoEvaluation EvaluateVisualOdometry(store::Store& store, const eval::VoEvalOptions& options) {
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const store::RigRecord rig = store.ResolveRig(traverse, options.rig);
  std::vector<Rigid3d> truth, estimate, wheel;
  for (const store::FrameInfo& frame : store.ListFrames(traverse.id, rig.id)) {
    const auto vo = store::FindVoFrame(store, frame.id);
    if (!vo) continue;
    if (!frame.T_site_body_truth) {
      throw InputError(store.db().path() + ": frame " + std::to_string(frame.id.value) + " has no ground-truth pose");
    }
    truth.push_back(*frame.T_site_body_truth);
    estimate.push_back(vo->T_site_body);
    if (frame.T_site_body_prior) wheel.push_back(*frame.T_site_body_prior);
  }
  if (truth.size() < 2) {
    throw InputError(store.db().path() + ": fewer than 2 frames of rig '" + rig.rig.name + "' have VO poses; run rovernav vo first");
  }
  if (wheel.size() != truth.size()) wheel.clear();
  const eval::VoEvaluation e = eval::ScoreVisualOdometry(truth, estimate, wheel);
  if (!options.plot_path.empty()) PlotVoTopView(options.plot_path, truth, estimate, wheel);
  return e;
}

eval::MapEvaluation EvaluateMapping(store::Store& store, const eval::MapEvalOptions& options) {
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const store::RigRecord rig = store.ResolveRig(traverse, options.rig);
  const eval::TruthDepthMaps truth_depth(options.truth_dir, rig.rig.name);
  eval::MapScorer scorer(options.max_range_m);
  const eval::RectifiedTruthDepth rectified_truth(rig.rig);
  for (const store::FrameInfo& info : store.ListFrames(traverse.id, rig.id)) {
    const auto map = store::FindMapFrame(store, info.id);
    if (!map) continue;
    const cv::Mat truth_left = truth_depth.LoadAt(info.timestamp_s);
    // Visibility in the right view: pinhole rigs, whose truth is on the pixels the map is made on.
    cv::Mat visible;
    if (!rig.rig.left_model) {
      const cv::Mat truth_right = truth_depth.LoadRightAt(info.timestamp_s);
      if (!truth_right.empty()) visible = eval::VisibleInBothViews(rig.rig, truth_left, truth_right);
    }
    scorer.AddFrame(map->camera, map->depth_m, rectified_truth.Of(truth_left), visible);
  }
  if (scorer.frames() == 0) {
    throw InputError(store.db().path() + ": no frame of rig '" + rig.rig.name + "' has a depth map; run rovernav map first");
  }
  return scorer.Result();
}

eval::HazardEvaluation EvaluateHazard(store::Store& store, const eval::HazardEvalOptions& options) {
  eval::CheckHazardEvalOptions(options);
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  CheckTruthOfTraverse(store, traverse, options.truth_dir);  // not another scene's rocks
  const std::vector<eval::TruthRock> rocks =
      eval::ReadTruthRocks(fs::path(options.truth_dir) / sim::kRocksCsv, eval::kHazardRockColumns);
  const store::RigRecord rig = store.ResolveRig(traverse, options.rig);
  const StoredHazardRun stored = ListHazardRun(store, traverse, rig);
  const hazard::OccupancyGrid grid = LoadFinalGrid(store, traverse, rig);
  eval::HazardRun run;
  run.rig = rig.rig;
  run.T_site_body = stored.T_site_body;
  for (const store::FrameId frame : stored.frames) run.frames.push_back(*store::FindHazardFrame(store, frame));
  run.grid = stored.grid;
  run.depth_source = stored.depth_source;
  run.final_grid = &grid;
  return eval::ScoreHazard(run, rocks, options);
}

eval::RoiEvaluation EvaluateRoi(store::Store& store, const eval::RoiEvalOptions& options) {
  eval::CheckRoiTruthFolder(options);
  const std::optional<eval::OrbitalRoiInput> orbital = ReadOrbitalRois(store, options);
  const std::optional<eval::RoverRoiInput> rover = ReadRoverRois(store, options);
  if (!orbital && !rover) throw InputError(store.db().path() + ": no orbital ROIs and no landmarks; run rovernav roi first");
  return eval::ScoreRoi(orbital, rover, options);
}

eval::LocalizeEvaluation EvaluateLocalization(store::Store& store, const eval::LocalizeEvalOptions& options) {
  const std::string where = store.db().path();
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const auto run = store::FindLocalizationRun(store, traverse.id, options.run_id);
  if (!run) {
    throw InputError(where + ": traverse '" + traverse.name + "' has no localization run" +
                     (options.run_id ? " with id " + std::to_string(*options.run_id) : std::string()) +
                     "; run rovernav localize first");
  }
  const store::RigRecord rig = store.GetRig(run->rig_id);
  eval::LocalizationRunTruth input;
  input.run_id = run->run_id;
  input.decision = run->decision;
  input.reason = run->reason;
  input.ties = run->n_ties;
  input.solve_s = run->solve_s;
  std::map<std::int64_t, std::size_t> index;
  for (const KeyframeRow& r : LocalizationKeyframes(store, traverse, rig)) {
    if (!r.frame.T_site_body_truth) {
      throw InputError(where + ": frame " + std::to_string(r.frame.id.value) + " has no ground-truth pose");
    }
    index[r.frame.id.value] = input.T_site_body_truth.size();
    input.T_site_body_truth.push_back(*r.frame.T_site_body_truth);
    input.T_site_body_vo.push_back(r.vo.T_site_body);
  }
  if (run->decision == "localized" && input.T_site_body_truth.size() >= 2) {
    for (const store::LocalizedPoseRecord& p : store::ListLocalizedPoses(store, run->run_id)) {
      const auto it = index.find(p.frame_id.value);
      if (it == index.end()) continue;
      input.localized.push_back({it->second, p.T_map_body.translation(), p.position_covariance});
    }
  }
  eval::LocalizationTracks tracks;
  eval::LocalizeEvaluation e = eval::ScoreLocalization(input, where, &tracks);
  if (!options.plot_path.empty()) {
    const store::TileRecord tile = store.GetTile(run->tile_id);
    const GeoContext geo(store.GetSite(traverse.site_id), tile);
    e.plot_note = PlotLocalizationTopView(options.plot_path, geo, tile, *run, tracks);
  }
  return e;
}

}  // namespace rovernav::pipeline
