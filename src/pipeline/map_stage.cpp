#include "pipeline/map_stage.h"
#include "pipeline/pds_ingest.h"
#include "pipeline/provenance.h"
#include "pipeline/stage_config.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "geometry/cahv_rectify.h"
#include "io/image_decode.h"
#include "pipeline/pose_source.h"
#include "store/map_table.h"
#include "store/vo_table.h"
#include "stereo/anytime.h"
#include "stereo/ground_fit.h"
#include "stereo/points.h"
#include "stereo/space_sweep.h"

namespace rovernav::pipeline {
namespace {

std::vector<float> MatToVector(const cv::Mat& m) {
  const cv::Mat continuous = m.isContinuous() ? m : m.clone();
  return {continuous.ptr<float>(), continuous.ptr<float>() + continuous.total()};
}

std::vector<float> Flatten(const std::vector<stereo::DepthPoint>& points) {
  std::vector<float> flat;
  flat.reserve(points.size() * 3);
  for (const auto& p : points) {
    for (int i = 0; i < 3; ++i) flat.push_back(static_cast<float>(p.p[i]));
  }
  return flat;
}

}  // namespace

MapRunSummary RunMapping(store::Store& store, const MapRunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  store::RigRecord rig = store.ResolveRig(traverse, options.rig);  // StereoFramesOnly may linearize it
  const std::vector<store::FrameInfo> all = StereoFramesOnly(store, store.ListFrames(traverse.id, rig.id), "map", &rig.rig);
  std::vector<store::FrameInfo> frames;
  if (options.frame_indices.empty()) {
    frames = all;
  } else {
    for (int index : options.frame_indices) {
      if (index < 0 || index >= static_cast<int>(all.size())) {
        throw InputError("--frames: index " + std::to_string(index) + " outside 0.." + std::to_string(all.size() - 1));
      }
      frames.push_back(all[static_cast<std::size_t>(index)]);
    }
  }
  if (options.sol) {
    // Each frame's depth map is its own: a sol's frames map independently of the others (rovernav batch).
    std::erase_if(frames, [&](const store::FrameInfo& f) { return !options.sol->Contains(f.sol); });
    if (frames.empty())
      throw InputError(store.db().path() + ": traverse '" + traverse.name + "' has no frames of rig '" + rig.rig.name +
                       "' on " + options.sol->Describe() + (options.frame_indices.empty() ? "" : " among --frames"));
  }
  MapRunSummary summary;
  summary.frames_total = static_cast<int>(frames.size());
  // The rig's depth maps come from one configuration: a run over other frames resumes it.
  const nlohmann::json config = config::ToJson(options);
  const StageTarget target{"map", "map of traverse '" + traverse.name + "', rig '" + rig.rig.name + "'", traverse.id.value,
                           rig.id.value, std::nullopt};
  if (!options.restart) {
    auto stored = store.db().Cached(
        "SELECT 1 FROM map_frames JOIN frames USING (frame_id) WHERE traverse_id = ? AND rig_id = ? LIMIT 1");
    stored->Bind(1, traverse.id.value).Bind(2, rig.id.value);
    RefuseOtherConfiguration(store, target, config, stored->Step());
  }
  bool recorded = false;
  if (options.restart) {
    std::vector<store::FrameId> ids;
    for (const auto& f : frames) ids.push_back(f.id);
    store::Transaction transaction(store.db());
    store::DeleteMapFrames(store, ids);
    transaction.Commit();
  }

  stereo::SweepOptions sweep;
  sweep.num_planes = options.num_planes;
  sweep.pyramid_level = options.pyramid_level;
  // window_px 0: the window follows the image width at the sweep's pyramid level.
  auto window_for_level = [&](int level) {
    const int width = stereo::IntrinsicsAtLevel(rig.rig.left, level).width;
    return std::clamp(static_cast<int>(std::lround(17.0 * width / 1024)) | 1, 5, 31);
  };
  sweep.window_size = options.window_px > 0 ? options.window_px : window_for_level(options.pyramid_level);
  sweep.cost = options.zncc ? stereo::CostKind::kZncc : stereo::CostKind::kSad;
  sweep.aggregate = options.aggregate;
  sweep.family = options.ground_parallel ? stereo::PlaneFamily::kGroundParallel : stereo::PlaneFamily::kFrontoParallel;
  sweep.min_height_m = options.min_height_m;
  sweep.max_height_m = options.max_height_m;
  sweep.refine_step_px = options.refine_step_px;
  sweep.refine_window_size = options.refine_window_px;
  sweep.refine_reject_at_edge = options.refine_reject_at_edge;
  sweep.min_refined_zncc = options.min_refined_zncc;
  sweep.left_right_max_planes = options.left_right_max_planes;
  sweep.occlusion_max_planes = options.occlusion_max_planes;
  sweep.speckle_max_px = options.speckle_max_px;
  sweep.speckle_max_diff_planes = options.speckle_max_diff_planes;
  sweep.fill_max_px = options.fill_max_px;
  sweep.fill_min_directions = options.fill_min_directions;
  sweep.fill_max_spread_planes = options.fill_max_spread_planes;
  sweep.uniqueness_ratio = options.uniqueness_ratio;
  sweep.min_depth_m = 0.5;
  sweep.max_depth_m = 2.5 * options.max_range_m;
  if (options.budget_s > 0) {
    sweep = stereo::AnytimeOptionsForBudget(options.budget_s, cv::Size(rig.rig.left.width, rig.rig.left.height), sweep);
    if (options.window_px == 0) sweep.window_size = window_for_level(sweep.pyramid_level);
  }
  // The speckle size is in full-resolution pixels: a region covers 4x fewer per pyramid level.
  if (sweep.speckle_max_px > 0) sweep.speckle_max_px = std::max(1, sweep.speckle_max_px >> (2 * sweep.pyramid_level));
  if (const std::string problem = sweep.Validate(); !problem.empty()) throw InputError("map options: " + problem);
  const StereoRectifier rectifier(rig.rig);  // CAHV-family rigs: the linearized pair

  std::optional<Progress> progress;
  if (options.show_progress) progress.emplace("map " + rig.rig.name, frames.size());
  double valid_fraction_sum = 0;
  for (const store::FrameInfo& info : frames) {
    if (progress) progress->Advance();
    if (store::FindMapFrame(store, info.id)) {
      ++summary.frames_already_done;
      continue;
    }
    const PlacedPose pose = PoseOf(store, info, options.pose_source);
    // The ground plane in the left camera frame from the rover's attitude: the body origin is the
    // ground contact point, so the camera's height is its mount height along the site's up axis.
    const Rigid3d T_site_left = pose.T_site_body * rig.rig.T_body_left;
    stereo::SweepOptions frame_sweep = sweep;
    frame_sweep.ground.up_left = T_site_left.linear().transpose() * Eigen::Vector3d::UnitZ();
    frame_sweep.ground.camera_height_m = (pose.T_site_body.linear() * rig.rig.T_body_left.translation()).z();

    const store::FrameRecord frame = store.GetFrame(info.id);
    const std::string name = "frame " + std::to_string(info.id.value);
    const cv::Mat left = rectifier.Left(io::ToGray8(io::DecodeImage(frame.left_image, name + " left image").pixels));
    const cv::Mat right = rectifier.Right(io::ToGray8(io::DecodeImage(frame.right_image, name + " right image").pixels));
    const auto sweep_start = std::chrono::steady_clock::now();
    // Facing a slope the terrain leaves the plane the rover stands on: the planes follow the
    // terrain in view where a coarse sweep finds its plane (stereo/ground_fit.h).
    bool ground_fitted = false;
    if (options.ground_parallel && options.fit_ground) {
      stereo::GroundFitOptions fit_options;
      fit_options.max_range_m = options.max_range_m;
      // The coarse sweep about 256 px wide: a quarter of a 1024 px NavCam, all of a small camera.
      fit_options.pyramid_level =
          std::clamp(static_cast<int>(std::lround(std::log2(rig.rig.left.width / 256.0))), 0, 4);
      if (const auto fit = stereo::FitGroundPlane(left, right, rig.rig, frame_sweep.ground, fit_options)) {
        frame_sweep = stereo::WithFittedGround(frame_sweep, *fit);
        ground_fitted = true;
      }
    }
    // A plane through the camera centre images to a line: the highest plane stays below the camera
    // (max_height_m suits a 1 m NavCam mast; a 0.5 m LocCam gets 0.45 m).
    frame_sweep.max_height_m = std::min(frame_sweep.max_height_m, 0.9 * frame_sweep.ground.camera_height_m);
    const stereo::DepthResult depth = stereo::SpaceSweep(frame_sweep).Run(left, right, rig.rig);
    const double sweep_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sweep_start).count();

    std::vector<stereo::DepthPoint> points = stereo::PointsFromDepth(depth.depth_m, depth.camera, depth.confidence, 0.1,
                                                                     2.5 * options.max_range_m, options.point_stride);
    stereo::TransformPoints(rig.rig.T_body_left, &points);
    const std::vector<float> points_rover = Flatten(points);
    stereo::TransformPoints(pose.T_site_body, &points);
    const std::vector<float> points_site = Flatten(points);

    // Elevation map in the site's axes, centred on the rover: points within max_range_m of it.
    const Eigen::Vector3d rover = pose.T_site_body.translation();
    std::vector<stereo::DepthPoint> local = points;
    for (auto& p : local) p.p -= Eigen::Vector3d(rover.x(), rover.y(), 0);
    stereo::ElevationMapOptions grid;
    grid.cell_size_m = options.cell_size_m;
    grid.min_x_m = -options.max_range_m;
    grid.max_x_m = options.max_range_m;
    grid.min_y_m = -options.max_range_m;
    grid.max_y_m = options.max_range_m;
    grid.max_range_m = options.max_range_m;
    grid.half_angle_deg = 0;  // the camera's own field of view bounds the sector
    // Stored cut to the cells the points cover: the square is 8 x 8 m for any image size (1.1 MB
    // a frame at 3 cm), the camera's sector a fraction of it.
    const stereo::ElevationMap elevation = stereo::CropToCoveredCells(stereo::BuildElevationMap(local, grid));

    store::Transaction transaction(store.db());
    if (!recorded) recorded = RecordStageRun(store, target, config, options.restart) > 0;
    store::MapFrameRecord record;
    record.frame_id = info.id;
    record.plane_family = options.ground_parallel ? "ground" : "fronto";
    record.num_planes = frame_sweep.num_planes;
    record.pyramid_level = frame_sweep.pyramid_level;
    record.window_px = frame_sweep.window_size;
    record.camera = depth.camera;
    record.depth_m = MatToVector(depth.depth_m);
    record.confidence = MatToVector(depth.confidence);
    record.valid_pixels = depth.valid_pixels;
    record.pose_source = pose.source;
    record.points_rover = points_rover;
    record.points_site = points_site;
    record.seconds = sweep_s;
    store::InsertMapFrame(store, record);
    store::ElevationMapRecord map;
    map.frame_id = info.id;
    map.cell_size_m = elevation.cell_size_m;
    map.min_x_m = elevation.min_x_m + rover.x();
    map.max_y_m = elevation.max_y_m + rover.y();
    map.rows = elevation.rows();
    map.cols = elevation.cols();
    map.mean_height_m = MatToVector(elevation.mean_height_m);
    map.min_height_m = MatToVector(elevation.min_height_m);
    map.max_height_m = MatToVector(elevation.max_height_m);
    const cv::Mat counts = elevation.count.isContinuous() ? elevation.count : elevation.count.clone();
    map.point_count.assign(counts.ptr<std::int32_t>(), counts.ptr<std::int32_t>() + counts.total());
    map.filled_cells = elevation.filled_cells;
    store::InsertElevationMap(store, map);
    store::InsertWorkloadCounters(store, info.id, "map",
                                  {{"pixel_planes", depth.workload.pixel_planes},
                                   {"window_px", depth.workload.window_size},
                                   {"pyramid_level", depth.workload.pyramid_level},
                                   {"image_width", rig.rig.left.width},
                                   {"image_height", rig.rig.left.height},
                                   {"level_width", depth.workload.width},
                                   {"level_height", depth.workload.height},
                                   {"num_planes", depth.workload.num_planes},
                                   // Where the pixels went (stereo::DepthResult): which check
                                   // rejected how many, for the density work of issue 29.
                                   {"valid_pixels", depth.valid_pixels},
                                   {"invalid_texture", depth.invalid_texture},
                                   {"invalid_unique", depth.invalid_unique},
                                   {"invalid_refine", depth.invalid_refine},
                                   {"invalid_speckle", depth.invalid_speckle},
                                   {"invalid_unobserved", depth.invalid_unobserved},
                                   {"invalid_occluded", depth.invalid_occluded},
                                   {"filled_pixels", depth.filled_pixels},
                                   {"ground_fitted", ground_fitted ? 1 : 0}});
    transaction.Commit();
    ++summary.frames_processed;
    valid_fraction_sum += static_cast<double>(depth.valid_pixels) / std::max(1, depth.camera.width * depth.camera.height);
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary.frames_processed > 0) summary.mean_valid_fraction = valid_fraction_sum / summary.frames_processed;
  return summary;
}

}  // namespace rovernav::pipeline
