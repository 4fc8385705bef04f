#include "store/hazard_table.h"

#include <Eigen/Geometry>

#include "core/error.h"
#include "store/blob.h"

namespace rovernav::store {

void InsertHazardFrame(Store& store, const HazardFrameRecord& r) {
  if (r.log_odds.size() != static_cast<std::size_t>(r.crop_rows) * r.crop_cols) {
    throw StoreError("hazard frame " + std::to_string(r.frame_id.value) + ": log_odds size does not match the crop");
  }
  const Eigen::Vector3d t = r.T_site_body.translation();
  const Eigen::Quaterniond q(r.T_site_body.linear());
  auto s = store.db().Cached(
      "INSERT INTO hazard_frames (frame_id, pose_source, x_m, y_m, z_m, qw, qx, qy, qz, sequence, resolution_m, "
      "origin_x_m, origin_y_m, width_cells, height_cells, height_threshold_m, occupancy_threshold, fov_depth_m, "
      "crop_ix, crop_iy, log_odds, cells_in_fov, candidates, seconds, min_obstacle_cells, depth_source) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, r.frame_id.value).Bind(2, r.pose_source).Bind(3, t.x()).Bind(4, t.y()).Bind(5, t.z());
  s->Bind(6, q.w()).Bind(7, q.x()).Bind(8, q.y()).Bind(9, q.z()).Bind(10, r.sequence);
  s->Bind(11, r.resolution_m).Bind(12, r.origin_x_m).Bind(13, r.origin_y_m).Bind(14, r.width_cells);
  s->Bind(15, r.height_cells).Bind(16, r.height_threshold_m).Bind(17, r.occupancy_threshold);
  s->Bind(18, r.fov_depth_m).Bind(19, r.crop_ix).Bind(20, r.crop_iy);
  s->Bind(21, EncodeArray<float>(r.log_odds, {static_cast<std::uint32_t>(r.crop_rows),
                                              static_cast<std::uint32_t>(r.crop_cols)}));
  s->Bind(22, r.cells_in_fov).Bind(23, static_cast<int>(r.candidates.size())).Bind(24, r.seconds);
  s->Bind(25, r.min_obstacle_cells).Bind(26, r.depth_source).Run();
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const HazardCandidateRecord& c = r.candidates[i];
    auto ci = store.db().Cached(
        "INSERT INTO hazard_candidates (frame_id, candidate, box_u_px, box_v_px, box_width_px, box_height_px, "
        "right_u_px, right_v_px, ncc, x_m, y_m, z_m, radius_m, height_m, median_depth_m, depth_std_m, c_md, c_std, "
        "c_v, c_h, n_points) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    ci->Bind(1, r.frame_id.value).Bind(2, static_cast<int>(i)).Bind(3, c.box_u_px).Bind(4, c.box_v_px);
    ci->Bind(5, c.box_width_px).Bind(6, c.box_height_px).Bind(7, c.right_u_px).Bind(8, c.right_v_px);
    ci->Bind(9, c.ncc).Bind(10, c.x_m).Bind(11, c.y_m).Bind(12, c.z_m).Bind(13, c.radius_m).Bind(14, c.height_m);
    ci->Bind(15, c.median_depth_m).Bind(16, c.depth_std_m).Bind(17, c.c_md).Bind(18, c.c_std).Bind(19, c.c_v);
    ci->Bind(20, c.c_h).Bind(21, c.n_points).Run();
  }
}

std::optional<HazardFrameRecord> FindHazardFrame(Store& store, FrameId frame) {
  auto s = store.db().Cached(
      "SELECT pose_source, x_m, y_m, z_m, qw, qx, qy, qz, sequence, resolution_m, origin_x_m, origin_y_m, "
      "width_cells, height_cells, height_threshold_m, occupancy_threshold, fov_depth_m, crop_ix, crop_iy, log_odds, "
      "cells_in_fov, seconds, min_obstacle_cells, depth_source FROM hazard_frames WHERE frame_id = ?");
  s->Bind(1, frame.value);
  if (!s->Step()) return std::nullopt;
  const std::string what = "hazard_frames row of frame " + std::to_string(frame.value);
  HazardFrameRecord r;
  r.frame_id = frame;
  r.pose_source = s->Text(0);
  const Eigen::Quaterniond q(s->Double(4), s->Double(5), s->Double(6), s->Double(7));
  r.T_site_body = Rigid3d::Identity();
  r.T_site_body.linear() = q.normalized().toRotationMatrix();
  r.T_site_body.translation() = Eigen::Vector3d(s->Double(1), s->Double(2), s->Double(3));
  r.sequence = static_cast<int>(s->Int(8));
  r.resolution_m = s->Double(9);
  r.origin_x_m = s->Double(10);
  r.origin_y_m = s->Double(11);
  r.width_cells = static_cast<int>(s->Int(12));
  r.height_cells = static_cast<int>(s->Int(13));
  r.height_threshold_m = s->Double(14);
  r.occupancy_threshold = s->Double(15);
  r.fov_depth_m = s->Double(16);
  r.crop_ix = static_cast<int>(s->Int(17));
  r.crop_iy = static_cast<int>(s->Int(18));
  std::vector<std::uint32_t> shape;
  r.log_odds = DecodeArray<float>(s->Blob(19), what + " log_odds", &shape);
  if (shape.size() != 2) throw StoreError(what + " log_odds: not a 2-D array");
  r.crop_rows = static_cast<int>(shape[0]);
  r.crop_cols = static_cast<int>(shape[1]);
  r.cells_in_fov = static_cast<int>(s->Int(20));
  r.seconds = s->Double(21);
  r.min_obstacle_cells = static_cast<int>(s->Int(22));
  r.depth_source = s->Text(23);

  auto c = store.db().Cached(
      "SELECT box_u_px, box_v_px, box_width_px, box_height_px, right_u_px, right_v_px, ncc, x_m, y_m, z_m, radius_m, "
      "height_m, median_depth_m, depth_std_m, c_md, c_std, c_v, c_h, n_points FROM hazard_candidates "
      "WHERE frame_id = ? ORDER BY candidate");
  c->Bind(1, frame.value);
  while (c->Step()) {
    HazardCandidateRecord k;
    k.box_u_px = static_cast<int>(c->Int(0));
    k.box_v_px = static_cast<int>(c->Int(1));
    k.box_width_px = static_cast<int>(c->Int(2));
    k.box_height_px = static_cast<int>(c->Int(3));
    k.right_u_px = static_cast<int>(c->Int(4));
    k.right_v_px = static_cast<int>(c->Int(5));
    k.ncc = c->Double(6);
    k.x_m = c->Double(7);
    k.y_m = c->Double(8);
    k.z_m = c->Double(9);
    k.radius_m = c->Double(10);
    k.height_m = c->Double(11);
    k.median_depth_m = c->Double(12);
    k.depth_std_m = c->Double(13);
    k.c_md = c->Double(14);
    k.c_std = c->Double(15);
    k.c_v = c->Double(16);
    k.c_h = c->Double(17);
    k.n_points = static_cast<int>(c->Int(18));
    r.candidates.push_back(k);
  }
  return r;
}

void DeleteHazardFrames(Store& store, const std::vector<FrameId>& frames) {
  for (FrameId frame : frames) {
    for (const char* sql : {"DELETE FROM hazard_candidates WHERE frame_id = ?", "DELETE FROM hazard_frames WHERE frame_id = ?",
                            "DELETE FROM workload_counters WHERE frame_id = ? AND stage = 'hazard'"}) {
      auto s = store.db().Cached(sql);
      s->Bind(1, frame.value).Run();
    }
  }
}

}  // namespace rovernav::store
