#include "pipeline/localize_stage.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "geometry/crs.h"
#include "geometry/geodesy.h"
#include "localize/localizer.h"
#include "pipeline/provenance.h"
#include "pipeline/stage_config.h"
#include "pipeline/localize_geo.h"
#include "store/localize_table.h"
#include "store/roi_table.h"

namespace rovernav::pipeline {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

localize::LandmarkClass ClassOf(const std::string& name) {
  return name == "outcrop" ? localize::LandmarkClass::kOutcrop : localize::LandmarkClass::kRock;
}

bool TableHasRows(store::Store& store, const std::string& table, store::TraverseId traverse) {
  if (!store.db().TableExists(table)) return false;
  auto count = store.db().Cached("SELECT COUNT(*) FROM " + table + " t JOIN frames f ON f.frame_id = t.frame_id "
                                 "WHERE f.traverse_id = ?");
  count->Bind(1, traverse.value);
  return count->Step() && count->Int(0) > 0;
}

nlohmann::json OptionsJson(const LocalizeRunOptions& o) {
  const localize::LocalizeOptions& l = o.localize;
  return {{"rig", o.rig},
          {"tile_id", o.tile_id},
          {"prior_sigma_m", l.prior_sigma_m},
          {"prior_sigma_deg", l.prior_sigma_deg},
          {"search_sigmas", l.search_sigmas},
          {"lost", l.lost},
          {"window_path_m", l.window_path_m},
          {"window_min_landmarks", l.window_min_landmarks},
          {"window_max_path_m", l.window_max_path_m},
          {"gate_m", l.gate_m},
          {"min_inliers", l.min_inliers},
          {"min_ambiguity_ratio", l.min_ambiguity_ratio},
          {"min_verified_window_fraction", l.min_verified_window_fraction},
          {"min_total_ties", l.min_total_ties},
          {"tie_sigma_px", l.tie_sigma_px},
          {"dem_sigma_m", l.dem_sigma_m},
          {"huber_sigmas", l.huber_sigmas},
          {"observation_sigma_px", o.observation_sigma_px},
          {"gap_sigma_m", o.gap_sigma_m},
          {"gap_sigma_deg", o.gap_sigma_deg},
          {"prior_offset_m", {o.prior_offset_east_m, o.prior_offset_north_m}},
          {"prior_offset_deg", o.prior_offset_deg},
          {"min_landmark_size_m", o.min_landmark_size_m},
          {"vo_sigma_scale", o.vo_sigma_scale},
          {"seed", l.seed}};
}

double SemiMajor(const Eigen::Matrix3d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance.topLeftCorner<2, 2>());
  return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

}  // namespace

std::string LocalizeRunOptions::Validate() const {
  if (tile_id <= 0) return "--tile is required (an orbital_tiles id of an orthoimage)";
  if (!(observation_sigma_px > 0) || !(gap_sigma_m > 0) || !(gap_sigma_deg > 0)) return "sigmas must be > 0";
  if (!std::isfinite(prior_offset_east_m) || !std::isfinite(prior_offset_north_m) || !(std::abs(prior_offset_deg) <= 180))
    return "prior_offset_east_m and prior_offset_north_m must be finite and prior_offset_deg within [-180, 180]";
  if (!(min_landmark_size_m >= 0)) return "min_landmark_size_m must be >= 0";
  for (double scale : vo_sigma_scale)
    if (!(scale > 0) || !std::isfinite(scale)) return "vo_sigma_scale values must be > 0";
  return localize.Validate();
}

std::vector<KeyframeRow> LocalizationKeyframes(store::Store& store, const store::TraverseRecord& traverse,
                                               const store::RigRecord& rig) {
  std::vector<KeyframeRow> all, keyframes;
  for (const store::FrameInfo& frame : store.ListFrames(traverse.id, rig.id)) {
    auto vo = store::FindVoFrame(store, frame.id);
    if (!vo) continue;
    all.push_back({frame, std::move(*vo)});
    if (all.back().vo.is_keyframe) keyframes.push_back(all.back());
  }
  return keyframes.size() >= 2 ? keyframes : all;
}

LocalizeRunSummary RunLocalization(store::Store& store, const LocalizeRunOptions& options) {
  const std::string invalid = options.Validate();
  const std::string where = store.db().path();
  if (!invalid.empty()) throw InputError("localize: " + invalid);
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const store::RigRecord rig = store.ResolveRig(traverse, options.rig);
  store::TileRecord tile;
  try {
    tile = store.GetTile(store::TileId{options.tile_id});
  } catch (const NotFoundError&) {
    throw InputError(where + ": no orbital tile with id " + std::to_string(options.tile_id) + " (see rovernav info)");
  }
  if (tile.kind != "image") {
    throw InputError(where + ": tile " + std::to_string(options.tile_id) + " is a " + tile.kind +
                     ", not an orthoimage; pass the image tile (its DEM is found through dem_tile_id)");
  }
  const GeoContext geo(store.GetSite(traverse.site_id), tile);

  // Keyframes and their relative motions.
  const std::vector<KeyframeRow> rows = LocalizationKeyframes(store, traverse, rig);
  if (rows.size() < 2) {
    throw InputError(where + ": traverse '" + traverse.name + "' has fewer than 2 VO poses of rig '" + rig.rig.name +
                     "'; run rovernav vo first");
  }
  localize::LocalizationInput input;
  std::map<std::int64_t, int> keyframe_of_frame;
  int vo_gaps = 0;
  const Eigen::DiagonalMatrix<double, 6> vo_sigma_scale(
      Eigen::Map<const Eigen::Matrix<double, 6, 1>>(options.vo_sigma_scale.data()));  // C' = D C D
  for (std::size_t k = 0; k < rows.size(); ++k) {
    localize::Keyframe kf;
    kf.frame_id = rows[k].frame.id.value;
    kf.T_site_body = rows[k].vo.T_site_body;
    if (k > 0) {
      const bool chained = rows[k].vo.motion_valid && rows[k].vo.keyframe_frame_id &&
                           rows[k].vo.keyframe_frame_id->value == rows[k - 1].frame.id.value;
      if (chained) {
        kf.T_prev_curr = rows[k].vo.T_prev_curr;
        kf.covariance_prev_curr = vo_sigma_scale * rows[k].vo.covariance_prev_curr * vo_sigma_scale;
      } else {
        ++vo_gaps;
        kf.T_prev_curr = rows[k - 1].vo.T_site_body.inverse() * rows[k].vo.T_site_body;
        const double r = options.gap_sigma_deg * M_PI / 180.0, t = options.gap_sigma_m;
        kf.covariance_prev_curr.setZero();
        kf.covariance_prev_curr.diagonal() << r * r, r * r, r * r, t * t, t * t, t * t;
      }
    }
    keyframe_of_frame[kf.frame_id] = static_cast<int>(k);
    input.keyframes.push_back(kf);
  }
  const StereoRig& stereo = rig.rig;
  input.camera = {stereo.left.fx, stereo.left.fy, stereo.left.cx, stereo.left.cy, stereo.BaselineM(), stereo.T_body_left};

  // Landmarks with their stereo observations in keyframes; placed from the first one with VO.
  const std::vector<store::LandmarkRecord> landmarks = store::ListLandmarks(store, traverse.id, rig.id);
  if (landmarks.empty()) {
    throw InputError(where + ": traverse '" + traverse.name + "' has no landmarks of rig '" + rig.rig.name +
                     "'; run rovernav roi --traverse on it first");
  }
  std::map<std::int64_t, std::vector<store::RoverRoiRecord>> observations;
  for (auto& r : store::ListLandmarkObservations(store, traverse.id, rig.id)) observations[*r.landmark_id].push_back(r);
  std::set<std::string> pose_sources;
  int skipped_observations = 0, skipped_landmarks = 0, observations_total = 0;
  std::vector<std::int64_t> landmark_ids;
  int small_landmarks = 0, inconsistent_observations = 0;
  for (const store::LandmarkRecord& l : landmarks) {
    pose_sources.insert(l.pose_source);
    if (l.size_m < options.min_landmark_size_m) {
      ++small_landmarks;
      continue;
    }
    localize::RoverLandmark lm;
    lm.landmark_id = l.landmark_id;
    lm.cls = ClassOf(l.roi_class);
    lm.size_m = l.size_m;
    lm.covariance = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(l.covariance.data());
    for (const store::RoverRoiRecord& r : observations[l.landmark_id]) {
      const auto it = keyframe_of_frame.find(r.frame_id.value);
      const Eigen::Vector3d p(*r.x_cam_m, *r.y_cam_m, *r.z_cam_m);  // not NULL: ListLandmarkObservations
      if (it == keyframe_of_frame.end() || !(p.z() > 0.1)) {
        ++skipped_observations;
        continue;
      }
      localize::Observation o;
      o.keyframe = it->second;
      o.u_px = input.camera.fx_px * p.x() / p.z() + input.camera.cx_px;
      o.v_px = input.camera.fy_px * p.y() / p.z() + input.camera.cy_px;
      o.disparity_px = input.camera.fx_px * input.camera.baseline_m / p.z();
      o.sigma_px = options.observation_sigma_px;
      if (lm.observations.empty()) {
        lm.p_site = input.keyframes[static_cast<std::size_t>(o.keyframe)].T_site_body * stereo.T_body_left * p;
      } else {
        // A merge the first observation's position cannot explain (the point behind this camera:
        // the reprojection has no value there, and Ceres would fail at its first evaluation).
        const Rigid3d T_site_cam = input.keyframes[static_cast<std::size_t>(o.keyframe)].T_site_body * stereo.T_body_left;
        if (!((T_site_cam.inverse() * lm.p_site).z() > 0.1)) {
          ++inconsistent_observations;
          continue;
        }
      }
      lm.observations.push_back(o);
    }
    if (lm.observations.empty()) {
      ++skipped_landmarks;
      continue;
    }
    observations_total += static_cast<int>(lm.observations.size());
    landmark_ids.push_back(l.landmark_id);
    input.landmarks.push_back(std::move(lm));
  }
  // Every landmark too small for the tile to resolve: a decision (not_localized, saying why), not
  // an error, since a short or pebbly traverse is what the data are, not a mistake of the user.
  std::string no_landmarks_reason;
  if (input.landmarks.empty() && small_landmarks > 0) {
    char size[32];
    std::snprintf(size, sizeof size, "%g", options.min_landmark_size_m);
    no_landmarks_reason = std::to_string(small_landmarks) + " of the " + std::to_string(landmarks.size()) +
                          " landmarks are smaller than min_landmark_size_m " + size +
                          " m and none of the others has a stereo observation in a VO keyframe: nothing to tie";
  }
  if (input.landmarks.empty() && no_landmarks_reason.empty()) {
    throw InputError(where + ": none of the " + std::to_string(landmarks.size()) + " landmarks of traverse '" +
                     traverse.name + "' has a stereo observation in a VO keyframe of rig '" + rig.rig.name + "'");
  }

  // Orbital ROIs in the map frame.
  std::vector<std::int64_t> roi_ids;
  int ground_rois = 0, shadow_corrected_rois = 0;
  for (const store::OrbitalRoiRecord& r : store::ListOrbitalRois(store, tile.id)) {
    if (r.roi_class == "ground") {
      ++ground_rois;
      continue;
    }
    localize::OrbitalRoi roi;
    roi.roi_id = r.roi_id;
    roi.cls = ClassOf(r.roi_class);
    roi.size_m = r.size_m;
    // Rocks stand where the shadow correction put them (schema 0011), else at the blob centroid.
    const bool ground = r.ground_lat_deg && r.ground_lon_deg;
    if (ground) ++shadow_corrected_rois;
    const Eigen::Vector3d p = geo.site.FromGeodetic({ground ? *r.ground_lat_deg : r.lat_deg, ground ? *r.ground_lon_deg : r.lon_deg,
                                                     r.elevation_m.value_or(geo.site.origin().height_m)});
    roi.p_map = p.head<2>();
    if (r.elevation_m) roi.elevation_m = p.z();
    roi_ids.push_back(r.roi_id);
    input.rois.push_back(roi);
  }
  if (input.rois.empty() && no_landmarks_reason.empty()) {
    throw InputError(where + ": tile " + std::to_string(tile.id.value) +
                     " has no rock or outcrop ROIs; run rovernav roi on the tile first");
  }
  input.pixel_scale_m = tile.pixel_scale_m;
  input.tile_bounds_m = geo.TileBoundsMap();
  if (options.prior_offset_east_m != 0 || options.prior_offset_north_m != 0 || options.prior_offset_deg != 0) {
    const Eigen::Vector3d pivot = input.keyframes.front().T_site_body.translation();
    Rigid3d T_offset = Rigid3d::Identity();
    T_offset.linear() = Eigen::AngleAxisd(options.prior_offset_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_offset.translation() = pivot - T_offset.linear() * pivot +
                             Eigen::Vector3d(options.prior_offset_east_m, options.prior_offset_north_m, 0);
    for (localize::Keyframe& kf : input.keyframes) kf.T_site_body = T_offset * kf.T_site_body;  // relative motions unchanged
    for (localize::RoverLandmark& lm : input.landmarks) {
      lm.p_site = T_offset * lm.p_site;
      lm.covariance = T_offset.linear() * lm.covariance * T_offset.linear().transpose();
    }
  }

  localize::LocalizationResult result;
  if (no_landmarks_reason.empty()) {
    result = localize::Localize(input, options.localize);
  } else {
    result.decision = "not_localized";
    result.reason = no_landmarks_reason;
  }

  // The run record and, when localized, its poses, landmarks and ties: one transaction.
  nlohmann::json inputs = {{"keyframes", input.keyframes.size()},
                           {"vo_gaps", vo_gaps},
                           {"landmarks", input.landmarks.size()},
                           {"landmarks_without_observations", skipped_landmarks},
                           {"landmarks_below_min_size", small_landmarks},
                           {"observations_behind_their_camera", inconsistent_observations},
                           {"observations", observations_total},
                           {"observations_not_in_keyframes", skipped_observations},
                           {"orbital_rois", input.rois.size()},
                           {"orbital_rois_ground_ignored", ground_rois},
                           {"orbital_rois_shadow_corrected", shadow_corrected_rois},
                           {"landmark_pose_sources", pose_sources},
                           {"dem_tile_id", tile.dem_tile_id ? nlohmann::json(tile.dem_tile_id->value) : nlohmann::json()},
                           {"pixel_scale_m", tile.pixel_scale_m},
                           {"mapping_outputs_present", TableHasRows(store, "map_frames", traverse.id)},
                           {"hazard_outputs_present", TableHasRows(store, "hazard_frames", traverse.id)},
                           {"mapping_outputs_used", false},
                           {"hazard_outputs_used", false}};
  nlohmann::json windows = nlohmann::json::array();
  for (const localize::WindowEvidence& w : result.windows) {
    windows.push_back({{"first_frame_id", input.keyframes[static_cast<std::size_t>(w.first_keyframe)].frame_id},
                       {"last_frame_id", input.keyframes[static_cast<std::size_t>(w.last_keyframe)].frame_id},
                       {"landmarks", w.landmarks},
                       {"inliers", w.inliers},
                       {"runner_up_inliers", w.runner_up_inliers},
                       {"ambiguity_ratio", w.ambiguity_ratio},
                       {"chance_inliers", w.chance_inliers},
                       {"search_radius_m", std::isfinite(w.search_radius_m) ? nlohmann::json(w.search_radius_m) : nlohmann::json("tile")},
                       {"verified", w.verified},
                       {"refined_ties", w.refined_ties},
                       {"confirmed", w.confirmed},
                       {"vo_chi2_per_dof", w.vo_chi2_per_dof},
                       {"note", w.note}});
  }
  nlohmann::json evidence = {{"anchor_window", result.anchor_window},
                             {"windows", windows},
                             {"normalized_tie_rms", std::isfinite(result.normalized_tie_rms) ? nlohmann::json(result.normalized_tie_rms) : nlohmann::json()},
                             {"ceres_iterations", result.ceres_iterations},
                             {"initial_cost", result.initial_cost},
                             {"final_cost", result.final_cost},
                             {"covariance_ok", result.covariance_ok},
                             {"covariance_s", result.covariance_s}};
  store::LocalizationRunRecord run;
  run.traverse_id = traverse.id;
  run.rig_id = rig.id;
  run.tile_id = tile.id;
  run.decision = result.decision;
  run.reason = result.reason;
  LocalizeRunOptions resolved = options;
  resolved.rig = rig.rig.name;
  run.options_json = OptionsJson(resolved).dump();
  run.inputs_json = inputs.dump();
  run.evidence_json = evidence.dump();
  run.ceres_summary = result.ceres_summary;
  run.n_ties = result.localized ? static_cast<int>(result.ties.size()) : 0;
  run.association_s = result.association_s;
  run.solve_s = result.solve_s;
  if (result.localized) {
    run.yaw_deg = result.yaw_rad * kRadToDeg;
    run.tx_m = result.translation_m.x();
    run.ty_m = result.translation_m.y();
    run.tz_m = result.translation_m.z();
    run.alignment_covariance = result.alignment_covariance;
  }
  store::Transaction transaction(store.db());
  const std::int64_t run_id = store::InsertLocalizationRun(store, run);
  // Each localization is a run of its own (never resumed): its configuration is recorded.
  RecordStageRun(store,
                 {"localize", "localize of traverse '" + traverse.name + "'", traverse.id.value, rig.id.value, tile.id.value},
                 config::ToJson(options), false);
  if (result.localized) {
    for (std::size_t k = 0; k < input.keyframes.size(); ++k) {
      store::LocalizedPoseRecord p;
      p.frame_id = store::FrameId{input.keyframes[k].frame_id};
      p.T_map_body = result.T_map_body[k];
      p.position_covariance = result.position_covariance[k];
      p.sigma_m = SemiMajor(p.position_covariance);
      p.yaw_deg = YawRad(p.T_map_body.linear()) * kRadToDeg;
      p.yaw_sigma_deg = result.yaw_sigma_rad[k] * kRadToDeg;
      p.geo = geo.ToGeo(p.T_map_body.translation());
      store::InsertLocalizedPose(store, run_id, p);
    }
    for (std::size_t l = 0; l < input.landmarks.size(); ++l) {
      if (result.landmark_rejected[l]) continue;  // its observations fit nowhere: no position
      store::LandmarkPositionRecord p;
      p.landmark_id = landmark_ids[l];
      p.p_map = result.landmark_map[l];
      p.covariance = result.landmark_covariance[l];
      p.sigma_m = SemiMajor(p.covariance);
      p.geo = geo.ToGeo(p.p_map);
      store::InsertLandmarkPosition(store, run_id, p);
    }
    for (const localize::Tie& t : result.ties) {
      store::LocalizationTieRecord tie;
      tie.landmark_id = landmark_ids[static_cast<std::size_t>(t.landmark)];
      tie.roi_id = roi_ids[static_cast<std::size_t>(t.roi)];
      tie.residual_e_m = t.residual_m.x();
      tie.residual_n_m = t.residual_m.y();
      if (std::isfinite(t.elevation_residual_m)) tie.residual_up_m = t.elevation_residual_m;
      store::InsertLocalizationTie(store, run_id, tie);
    }
  }
  transaction.Commit();

  LocalizeRunSummary summary;
  summary.run_id = run_id;
  summary.decision = result.decision;
  summary.reason = result.reason;
  summary.keyframes = static_cast<int>(input.keyframes.size());
  summary.landmarks = static_cast<int>(input.landmarks.size());
  summary.observations = observations_total;
  summary.rois = static_cast<int>(input.rois.size());
  summary.ties = run.n_ties;
  summary.rejected_landmarks =
      static_cast<int>(std::count(result.landmark_rejected.begin(), result.landmark_rejected.end(), 1));
  summary.association_s = result.association_s;
  summary.solve_s = result.solve_s;
  return summary;
}

}  // namespace rovernav::pipeline
