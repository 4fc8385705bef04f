#include "store/vo_table.h"

#include "core/error.h"
#include "store/blob.h"

namespace rovernav::store {
namespace {

std::vector<std::uint8_t> EncodeCovariance(const Covariance6d& covariance) {
  std::vector<double> values(36);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) values[r * 6 + c] = covariance(r, c);
  }
  return EncodeArray<double>(values, {6, 6});
}

Covariance6d DecodeCovariance(const std::vector<std::uint8_t>& blob, const std::string& what) {
  std::vector<std::uint32_t> shape;
  const auto values = DecodeArray<double>(blob, what, &shape);
  if (shape != std::vector<std::uint32_t>{6, 6}) throw StoreError(what + ": expected a 6x6 covariance");
  Covariance6d covariance;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) covariance(r, c) = values[r * 6 + c];
  }
  return covariance;
}

void BindPose(Statement& s, int first, const Rigid3d& T) {
  const Eigen::Quaterniond q = RotationOf(T);
  const double values[7] = {T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 7; ++i) s.Bind(first + i, values[i]);
}

Rigid3d ReadPose(const Statement& s, int first) {
  return MakeRigid({s.Double(first), s.Double(first + 1), s.Double(first + 2)},
                   Eigen::Quaterniond(s.Double(first + 3), s.Double(first + 4), s.Double(first + 5), s.Double(first + 6)));
}

std::uint32_t Rows(std::size_t values, std::size_t per_row) { return static_cast<std::uint32_t>(values / per_row); }

}  // namespace

void InsertVoFrame(Store& store, const VoFrameRecord& r) {
  auto s = store.db().Cached(
      "INSERT INTO vo_frames (frame_id, keypoints_left, keypoints_right, descriptors_left, descriptors_right, "
      "stereo_matches, temporal_matches_left, temporal_matches_right, circular_matches, inliers, rms_reprojection_px, "
      "motion_valid, is_keyframe, keyframe_frame_id, rel_x_m, rel_y_m, rel_z_m, rel_qw, rel_qx, rel_qy, rel_qz, "
      "rel_covariance, x_m, y_m, z_m, qw, qx, qy, qz, covariance, message) VALUES "
      "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s->Bind(1, r.frame_id.value);
  s->Bind(2, EncodeArray<float>(r.keypoints_left, {Rows(r.keypoints_left.size(), 3), 3}));
  s->Bind(3, EncodeArray<float>(r.keypoints_right, {Rows(r.keypoints_right.size(), 3), 3}));
  s->Bind(4, EncodeArray<std::uint8_t>(r.descriptors_left, {Rows(r.descriptors_left.size(), 128), 128}));
  s->Bind(5, EncodeArray<std::uint8_t>(r.descriptors_right, {Rows(r.descriptors_right.size(), 128), 128}));
  s->Bind(6, r.stereo_matches).Bind(7, r.temporal_matches_left).Bind(8, r.temporal_matches_right);
  s->Bind(9, r.circular_matches).Bind(10, r.inliers).Bind(11, r.rms_reprojection_px);
  s->Bind(12, r.motion_valid ? 1 : 0).Bind(13, r.is_keyframe ? 1 : 0);
  if (r.keyframe_frame_id) {
    s->Bind(14, r.keyframe_frame_id->value);
  } else {
    s->BindNull(14);
  }
  BindPose(*s, 15, r.T_prev_curr);
  s->Bind(22, EncodeCovariance(r.covariance_prev_curr));
  BindPose(*s, 23, r.T_site_body);
  s->Bind(30, EncodeCovariance(r.covariance_site_body));
  s->Bind(31, r.message);
  s->Run();
}

std::optional<VoFrameRecord> FindVoFrame(Store& store, FrameId frame) {
  auto s = store.db().Cached(
      "SELECT frame_id, keypoints_left, keypoints_right, descriptors_left, descriptors_right, stereo_matches, "
      "temporal_matches_left, temporal_matches_right, circular_matches, inliers, rms_reprojection_px, motion_valid, "
      "is_keyframe, keyframe_frame_id, rel_x_m, rel_y_m, rel_z_m, rel_qw, rel_qx, rel_qy, rel_qz, rel_covariance, "
      "x_m, y_m, z_m, qw, qx, qy, qz, covariance, message FROM vo_frames WHERE frame_id = ?");
  s->Bind(1, frame.value);
  if (!s->Step()) return std::nullopt;
  const std::string what = "vo_frames row of frame " + std::to_string(frame.value);
  VoFrameRecord r;
  r.frame_id = FrameId{s->Int(0)};
  r.keypoints_left = DecodeArray<float>(s->Blob(1), what + " keypoints_left");
  r.keypoints_right = DecodeArray<float>(s->Blob(2), what + " keypoints_right");
  r.descriptors_left = DecodeArray<std::uint8_t>(s->Blob(3), what + " descriptors_left");
  r.descriptors_right = DecodeArray<std::uint8_t>(s->Blob(4), what + " descriptors_right");
  r.stereo_matches = static_cast<int>(s->Int(5));
  r.temporal_matches_left = static_cast<int>(s->Int(6));
  r.temporal_matches_right = static_cast<int>(s->Int(7));
  r.circular_matches = static_cast<int>(s->Int(8));
  r.inliers = static_cast<int>(s->Int(9));
  r.rms_reprojection_px = s->Double(10);
  r.motion_valid = s->Int(11) != 0;
  r.is_keyframe = s->Int(12) != 0;
  if (!s->IsNull(13)) r.keyframe_frame_id = FrameId{s->Int(13)};
  r.T_prev_curr = ReadPose(*s, 14);
  r.covariance_prev_curr = DecodeCovariance(s->Blob(21), what + " rel_covariance");
  r.T_site_body = ReadPose(*s, 22);
  r.covariance_site_body = DecodeCovariance(s->Blob(29), what + " covariance");
  r.message = s->Text(30);
  return r;
}

void DeleteVoFrames(Store& store, const std::vector<FrameId>& frames) {
  for (FrameId frame : frames) {
    {
      auto s = store.db().Cached("DELETE FROM vo_frames WHERE frame_id = ?");
      s->Bind(1, frame.value).Run();
    }
    auto s = store.db().Cached("DELETE FROM workload_counters WHERE frame_id = ? AND stage = 'vo'");
    s->Bind(1, frame.value).Run();
  }
}

void InsertWorkloadCounters(Store& store, FrameId frame, const std::string& stage, const WorkloadCounters& counters) {
  auto s = store.db().Cached(
      "INSERT INTO workload_counters (frame_id, stage, counter, value) VALUES (?, ?, ?, ?) "
      "ON CONFLICT (frame_id, stage, counter) DO UPDATE SET value = excluded.value");
  for (const auto& [counter, value] : counters) {
    s->Bind(1, frame.value).Bind(2, stage).Bind(3, counter).Bind(4, value).Run();
    s->Reset();
  }
}

WorkloadCounters GetWorkloadCounters(Store& store, FrameId frame, const std::string& stage) {
  auto s = store.db().Cached("SELECT counter, value FROM workload_counters WHERE frame_id = ? AND stage = ?");
  s->Bind(1, frame.value).Bind(2, stage);
  WorkloadCounters counters;
  while (s->Step()) counters[s->Text(0)] = s->Int(1);
  return counters;
}

}  // namespace rovernav::store
