#include "pipeline/hazard_stage.h"
#include "pipeline/pds_ingest.h"
#include "pipeline/provenance.h"
#include "pipeline/stage_config.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>

#include "core/error.h"
#include "core/progress.h"
#include "geometry/cahv_rectify.h"
#include "io/image_decode.h"
#include "eval/truth_depth.h"
#include "store/hazard_table.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {
namespace {

// The detector takes BGR or 8-bit grey; 16-bit or 4-channel downlinks go to grey.
cv::Mat DetectorImage(const cv::Mat& pixels) {
  if (pixels.depth() == CV_8U && (pixels.channels() == 1 || pixels.channels() == 3)) return pixels;
  return io::ToGray8(pixels);
}

store::HazardCandidateRecord ToRecord(const hazard::ObstacleCandidate& c) {
  store::HazardCandidateRecord r;
  r.box_u_px = c.box_left.x;
  r.box_v_px = c.box_left.y;
  r.box_width_px = c.box_left.width;
  r.box_height_px = c.box_left.height;
  r.right_u_px = c.box_right.x;
  r.right_v_px = c.box_right.y;
  r.ncc = c.ncc;
  r.x_m = c.position_site.x();
  r.y_m = c.position_site.y();
  r.z_m = c.position_site.z();
  r.radius_m = c.radius_m;
  r.height_m = c.height_m;
  r.median_depth_m = c.median_depth_m;
  r.depth_std_m = c.depth_std_m;
  r.c_md = c.c_md;
  r.c_std = c.c_std;
  r.c_v = c.c_v;
  r.c_h = c.c_h;
  r.n_points = c.n_points;
  return r;
}

hazard::GridOptions GridOfRecord(const store::HazardFrameRecord& r, hazard::GridOptions base) {
  base.resolution_m = r.resolution_m;
  base.origin_xy_m = {r.origin_x_m, r.origin_y_m};
  base.width_cells = r.width_cells;
  base.height_cells = r.height_cells;
  base.height_threshold_m = r.height_threshold_m;
  base.occupancy_threshold = r.occupancy_threshold;
  base.min_obstacle_cells = r.min_obstacle_cells;
  base.fov_depth_m = r.fov_depth_m;
  return base;
}

void Overlay(const store::HazardFrameRecord& r, hazard::OccupancyGrid* grid) {
  const cv::Mat crop(r.crop_rows, r.crop_cols, CV_32F, const_cast<float*>(r.log_odds.data()));
  try {
    grid->OverlayLogOdds(cv::Rect(r.crop_ix, r.crop_iy, r.crop_cols, r.crop_rows), crop);
  } catch (const InputError& e) {
    throw StoreError("hazard_frames row of frame " + std::to_string(r.frame_id.value) + ": " + e.what());
  }
}

std::optional<store::HazardFrameRecord> FirstStoredFrame(store::Store& store, const store::TraverseRecord& traverse,
                                                         const store::RigRecord& rig) {
  auto s = store.db().Cached(
      "SELECT h.frame_id FROM hazard_frames h JOIN frames f USING (frame_id) WHERE f.traverse_id = ? AND f.rig_id = ? "
      "ORDER BY h.sequence LIMIT 1");
  s->Bind(1, traverse.id.value).Bind(2, rig.id.value);
  if (!s->Step()) return std::nullopt;
  const store::FrameId id{s->Int(0)};
  return store::FindHazardFrame(store, id);
}

}  // namespace

std::string HazardRunOptions::Validate() const {
  if (const std::string e = detector.Validate(); !e.empty()) return "detector: " + e;
  if (const std::string e = grid.Validate(); !e.empty()) return "grid: " + e;
  if (!(grid_margin_m >= 0) || !std::isfinite(grid_margin_m)) return "grid_margin_m must be >= 0";
  for (std::size_t i = 1; i < frame_indices.size(); ++i) {
    if (frame_indices[i] <= frame_indices[i - 1]) return "frame indices must be increasing";
  }
  return {};
}

HazardRunSummary RunHazardDetection(store::Store& store, const HazardRunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string e = options.Validate(); !e.empty()) throw InputError("hazard options: " + e);
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  store::RigRecord rig = store.ResolveRig(traverse, options.rig);  // StereoFramesOnly may linearize it
  const std::vector<store::FrameInfo> all = StereoFramesOnly(store, store.ListFrames(traverse.id, rig.id), "hazard", &rig.rig);
  if (all.empty()) {
    throw InputError(store.db().path() + ": traverse '" + traverse.name + "' has no frames of rig '" + rig.rig.name + "'");
  }
  std::vector<int> positions = options.frame_indices;
  if (positions.empty()) {
    for (int i = 0; i < static_cast<int>(all.size()); ++i) positions.push_back(i);
  }
  for (int index : positions) {
    if (index < 0 || index >= static_cast<int>(all.size())) {
      throw InputError("--frames: index " + std::to_string(index) + " outside 0.." + std::to_string(all.size() - 1));
    }
  }
  HazardRunSummary summary;
  summary.frames_total = static_cast<int>(positions.size());
  // Poses first: a missing pose fails before anything is written.
  std::vector<PlacedPose> poses;
  for (int index : positions) poses.push_back(PoseOf(store, all[static_cast<std::size_t>(index)], options.pose_source));

  const hazard::ObstacleDetector detector(rig.rig, options.detector);
  const StereoRectifier rectifier(rig.rig);  // CAHV-family rigs: the linearized pair
  // Truth depth maps: every selected frame's must exist before anything is written.
  std::optional<eval::TruthDepthMaps> truth_depth;
  if (!options.truth_depth_dir.empty()) {
    if (rectifier.warps()) {  // the truth is of the original camera's pixels, not the rectified ones
      throw InputError("--truth-depth needs a pinhole rig; rig '" + rig.rig.name + "' has CAHV-family cameras");
    }
    if (!detector.AcceptsDepthMaps()) {
      throw InputError("--truth-depth needs the dense path on a rectified rig; rig '" + rig.rig.name + "' is not");
    }
    truth_depth.emplace(options.truth_depth_dir, rig.rig.name);
    for (int index : positions) {
      const std::filesystem::path path = truth_depth->PathAt(all[static_cast<std::size_t>(index)].timestamp_s);
      if (!std::filesystem::is_regular_file(path)) throw InputError(path.string() + ": no such depth map");
    }
  }

  // A resumed run continues the stored grid: its frames' depths must come from the same source.
  const std::string depth_source = truth_depth ? kDepthFromTruth : kDepthFromStereo;
  {
    std::vector<std::int64_t> restarted;
    if (options.restart) {
      for (int index : positions) restarted.push_back(all[static_cast<std::size_t>(index)].id.value);
    }
    auto s = store.db().Cached(
        "SELECT h.frame_id, h.depth_source FROM hazard_frames h JOIN frames f USING (frame_id) "
        "WHERE f.traverse_id = ? AND f.rig_id = ? AND h.depth_source != ?");
    s->Bind(1, traverse.id.value).Bind(2, rig.id.value).Bind(3, depth_source);
    while (s->Step()) {
      if (std::find(restarted.begin(), restarted.end(), s->Int(0)) != restarted.end()) continue;
      throw InputError(store.db().path() + ": the stored hazard run of traverse '" + traverse.name +
                       "' took its depths from " + s->Text(1) + ", this one from " + depth_source +
                       "; give --restart over all frames to recompute it");
    }
  }

  // The stored grid comes from one configuration: resuming it under another is refused.
  const nlohmann::json config = config::ToJson(options);
  const StageTarget target{"hazard", "hazard of traverse '" + traverse.name + "', rig '" + rig.rig.name + "'",
                           traverse.id.value, rig.id.value, std::nullopt};
  if (!options.restart) RefuseOtherConfiguration(store, target, config, FirstStoredFrame(store, traverse, rig).has_value());
  bool recorded = false;

  store::Transaction restart(store.db());
  if (options.restart) {
    std::vector<store::FrameId> ids;
    for (int index : positions) ids.push_back(all[static_cast<std::size_t>(index)].id);
    store::DeleteHazardFrames(store, ids);
  }
  // Grid geometry: that of the stored run when there is one (resume), else the selected frames'
  // positions plus the field-of-view depth and a margin, snapped to whole cells.
  hazard::GridOptions grid_options = options.grid;
  if (const auto stored = FirstStoredFrame(store, traverse, rig)) {
    grid_options = GridOfRecord(*stored, options.grid);
  } else {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const PlacedPose& p : poses) {
      lo = lo.cwiseMin(p.T_site_body.translation().head<2>());
      hi = hi.cwiseMax(p.T_site_body.translation().head<2>());
    }
    const double pad = options.grid.fov_depth_m + options.grid_margin_m, r = options.grid.resolution_m;
    const Eigen::Vector2d origin = ((lo.array() - pad) / r).floor() * r;
    grid_options.origin_xy_m = origin;
    grid_options.width_cells = static_cast<int>(std::ceil((hi.x() + pad - origin.x()) / r));
    grid_options.height_cells = static_cast<int>(std::ceil((hi.y() + pad - origin.y()) / r));
  }
  restart.Commit();
  hazard::OccupancyGrid grid(grid_options);

  std::optional<Progress> progress;
  if (options.show_progress) progress.emplace("hazard " + rig.rig.name, positions.size());
  double frame_seconds = 0;
  for (std::size_t k = 0; k < positions.size(); ++k) {
    if (progress) progress->Advance();
    const store::FrameInfo& info = all[static_cast<std::size_t>(positions[k])];
    if (const auto stored = store::FindHazardFrame(store, info.id)) {
      Overlay(*stored, &grid);  // resume: the grid continues from the stored cells
      ++summary.frames_already_done;
      continue;
    }
    const store::FrameRecord frame = store.GetFrame(info.id);
    const std::string name = store.db().path() + ": frame " + std::to_string(info.id.value);
    const cv::Mat left = rectifier.Left(DetectorImage(io::DecodeImage(frame.left_image, name + " left image").pixels));
    const cv::Mat right = rectifier.Right(DetectorImage(io::DecodeImage(frame.right_image, name + " right image").pixels));
    const Rigid3d& T_site_body = poses[k].T_site_body;
    const cv::Mat depth_left_m = truth_depth ? truth_depth->LoadAt(info.timestamp_s) : cv::Mat();
    const auto frame_start = std::chrono::steady_clock::now();
    const hazard::FrameDetections detections = detector.Detect(left, right, T_site_body, depth_left_m);
    const hazard::GridUpdate update = grid.Update(detections, T_site_body, rig.rig);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - frame_start).count();
    frame_seconds += seconds;

    store::HazardFrameRecord record;
    record.frame_id = info.id;
    record.pose_source = poses[k].source;
    record.depth_source = depth_source;
    record.T_site_body = T_site_body;
    record.sequence = positions[k];
    record.resolution_m = grid_options.resolution_m;
    record.origin_x_m = grid_options.origin_xy_m.x();
    record.origin_y_m = grid_options.origin_xy_m.y();
    record.width_cells = grid_options.width_cells;
    record.height_cells = grid_options.height_cells;
    record.height_threshold_m = grid_options.height_threshold_m;
    record.occupancy_threshold = grid_options.occupancy_threshold;
    record.min_obstacle_cells = grid_options.min_obstacle_cells;
    record.fov_depth_m = grid_options.fov_depth_m;
    const cv::Rect cells = grid.FieldOfViewCells(T_site_body, rig.rig);
    record.crop_ix = cells.x;
    record.crop_iy = cells.y;
    record.crop_cols = cells.width;
    record.crop_rows = cells.height;
    if (!cells.empty()) {
      const cv::Mat crop = grid.CropLogOdds(cells);
      record.log_odds.assign(crop.ptr<float>(), crop.ptr<float>() + crop.total());
    }
    record.cells_in_fov = update.cells_in_fov;
    record.seconds = seconds;
    for (const hazard::ObstacleCandidate& c : detections.candidates) record.candidates.push_back(ToRecord(c));
    const hazard::Workload& w = detections.workload;
    store::Transaction transaction(store.db());
    if (!recorded) recorded = RecordStageRun(store, target, config, options.restart) > 0;
    store::InsertHazardFrame(store, record);
    store::InsertWorkloadCounters(store, info.id, "hazard",
                                  {{"pixels_filtered", w.pixels_filtered},
                                   {"boxes", w.boxes},
                                   {"boxes_matched", w.boxes_matched},
                                   {"template_match_area_px", w.template_match_area_px},
                                   {"template_match_ops", w.template_match_ops},
                                   {"fast_corners", w.fast_corners},
                                   {"descriptors", w.descriptors},
                                   {"pairs_compared", w.pairs_compared},
                                   {"disparity_ops", w.disparity_ops},
                                   {"disparity_window_px", options.detector.dense.block_px},
                                   {"matches", w.matches},
                                   {"points_triangulated", w.points_triangulated},
                                   {"cells_in_fov", update.cells_in_fov},
                                   {"image_width", left.cols},
                                   {"image_height", left.rows}});
    transaction.Commit();
    ++summary.frames_processed;
    summary.candidates += static_cast<int>(detections.candidates.size());
  }
  summary.obstacle_cells = cv::countNonZero(grid.ObstacleMask());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary.frames_processed > 0) summary.mean_frame_seconds = frame_seconds / summary.frames_processed;
  summary.depth_source = depth_source;
  return summary;
}

std::string DescribeDepthSource(const std::string& depth_source) {
  if (depth_source == kDepthFromStereo) return depth_source;
  return depth_source + " (hazard --truth-depth: a diagnostic, not an operational result)";
}

StoredHazardRun ListHazardRun(store::Store& store, const store::TraverseRecord& traverse, const store::RigRecord& rig) {
  StoredHazardRun run;
  std::vector<store::FrameId> ids;
  {
    auto s = store.db().Cached(
        "SELECT h.frame_id FROM hazard_frames h JOIN frames f USING (frame_id) WHERE f.traverse_id = ? AND "
        "f.rig_id = ? ORDER BY h.sequence");
    s->Bind(1, traverse.id.value).Bind(2, rig.id.value);
    while (s->Step()) ids.push_back(store::FrameId{s->Int(0)});
  }
  if (ids.empty()) {
    throw InputError(store.db().path() + ": traverse '" + traverse.name + "' has no hazard frames of rig '" +
                     rig.rig.name + "'; run rovernav hazard first");
  }
  for (store::FrameId id : ids) {
    const store::HazardFrameRecord r = *store::FindHazardFrame(store, id);
    if (run.frames.empty()) run.grid = GridOfRecord(r, hazard::GridOptions{});
    run.depth_source = run.frames.empty() || r.depth_source == run.depth_source ? r.depth_source : "mixed";
    run.frames.push_back(id);
    run.T_site_body.push_back(r.T_site_body);
  }
  return run;
}

hazard::OccupancyGrid LoadFinalGrid(store::Store& store, const store::TraverseRecord& traverse,
                                    const store::RigRecord& rig) {
  const StoredHazardRun run = ListHazardRun(store, traverse, rig);
  hazard::OccupancyGrid grid(run.grid);
  for (store::FrameId id : run.frames) Overlay(*store::FindHazardFrame(store, id), &grid);
  return grid;
}

}  // namespace rovernav::pipeline
