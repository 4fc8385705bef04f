#include "pipeline/vo_stage.h"
#include "pipeline/pds_ingest.h"
#include "pipeline/provenance.h"
#include "pipeline/stage_config.h"

#include <chrono>
#include <set>

#include "core/error.h"
#include "core/progress.h"
#include "geometry/cahv_rectify.h"
#include "io/image_decode.h"
#include "store/vo_table.h"
#include "vo/stereo_odometry.h"

namespace rovernav::pipeline {
namespace {

std::vector<float> PackKeypoints(const std::vector<features::Corner>& corners) {
  std::vector<float> packed;
  packed.reserve(corners.size() * 3);
  for (const features::Corner& c : corners) {
    packed.push_back(c.x);
    packed.push_back(c.y);
    packed.push_back(c.strength);
  }
  return packed;
}

std::vector<std::uint8_t> PackDescriptors(const cv::Mat& descriptors) {
  if (descriptors.empty()) return {};
  const cv::Mat continuous = descriptors.isContinuous() ? descriptors : descriptors.clone();
  return {continuous.data, continuous.data + continuous.total() * continuous.elemSize()};
}

store::WorkloadCounters CountersOf(const vo::Workload& w) {
  return {{"image_width", w.image_width},
          {"image_height", w.image_height},
          {"pixels_convolved", w.pixels_convolved},
          {"corners_detected", w.corners_detected},
          {"corners_selected", w.corners_selected},
          {"descriptors_computed", w.descriptors_computed},
          {"pairs_compared_stereo", w.pairs_compared_stereo},
          {"pairs_compared_temporal_left", w.pairs_compared_temporal_left},
          {"pairs_compared_temporal_right", w.pairs_compared_temporal_right},
          {"ransac_iterations", w.ransac_iterations},
          {"triangulated_points", w.triangulated_points}};
}

struct GrayPair {
  cv::Mat left, right;
};

GrayPair LoadPair(store::Store& store, store::FrameId id, const StereoRectifier& rectifier) {
  const store::FrameRecord frame = store.GetFrame(id);
  const std::string name = "frame " + std::to_string(id.value);
  return {rectifier.Left(io::ToGray8(io::DecodeImage(frame.left_image, name + " left image (" + frame.left_path + ")").pixels)),
          rectifier.Right(io::ToGray8(io::DecodeImage(frame.right_image, name + " right image (" + frame.right_path + ")").pixels))};
}

Rigid3d InitialPoseOf(const store::FrameInfo& first, InitialPose choice) {
  if (choice == InitialPose::kPrior && first.T_site_body_prior) return *first.T_site_body_prior;
  if (choice != InitialPose::kIdentity && first.T_site_body_truth) return *first.T_site_body_truth;
  if (choice != InitialPose::kIdentity && first.T_site_body_prior) return *first.T_site_body_prior;
  return Rigid3d::Identity();
}

}  // namespace

VoRunSummary RunVisualOdometry(store::Store& store, const VoRunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  store::RigRecord rig = store.ResolveRig(traverse, options.rig);  // StereoFramesOnly may linearize it
  std::vector<store::FrameInfo> listed = store.ListFrames(traverse.id, rig.id);
  if (options.sol) {
    // A sol is a run of its own (a mission's localization resets per drive): the frames of that
    // sol only, so that sols are independent and can run in parallel (rovernav batch).
    std::erase_if(listed, [&](const store::FrameInfo& f) { return !options.sol->Contains(f.sol); });
    if (listed.empty())
      throw InputError(store.db().path() + ": traverse '" + traverse.name + "' has no frames of rig '" + rig.rig.name +
                       "' on " + options.sol->Describe());
    if (options.sol->first != options.sol->last) {
      // A range is its sols one after another, each the run `--sol N` alone would make.
      std::set<int> sols;
      for (const store::FrameInfo& f : listed) sols.insert(f.sol);
      VoRunSummary total;
      for (int sol : sols) {
        VoRunOptions one = options;
        one.sol = SolRange{sol, sol};
        const VoRunSummary s = RunVisualOdometry(store, one);
        total.frames_total += s.frames_total;
        total.frames_processed += s.frames_processed;
        total.frames_already_done += s.frames_already_done;
        total.frames_lost += s.frames_lost;
      }
      total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return total;
    }
  }
  const std::vector<store::FrameInfo> frames = StereoFramesOnly(store, listed, "vo", &rig.rig);
  VoRunSummary summary;
  summary.frames_total = static_cast<int>(frames.size());
  if (frames.empty()) return summary;

  const vo::StereoOdometryOptions& vo_options = options.odometry;
  if (const std::string problem = vo_options.Validate(); !problem.empty()) throw InputError("vo options: " + problem);

  std::vector<store::FrameId> ids;
  for (const auto& f : frames) ids.push_back(f.id);
  if (options.restart) {
    store::Transaction transaction(store.db());
    store::DeleteVoFrames(store, ids);
    transaction.Commit();
  }
  // Resume after the last stored frame: VO is sequential, so the frames must be a prefix.
  std::size_t first_todo = 0;
  while (first_todo < frames.size() && store::FindVoFrame(store, frames[first_todo].id)) ++first_todo;
  for (std::size_t i = first_todo; i < frames.size(); ++i) {
    if (store::FindVoFrame(store, frames[i].id)) {
      throw InputError(store.db().path() + ": VO rows of traverse '" + traverse.name +
                       "' have a gap before frame " + std::to_string(frames[i].id.value) + "; run with --restart");
    }
  }
  summary.frames_already_done = static_cast<int>(first_todo);
  const nlohmann::json config = config::ToJson(options);
  const StageTarget target{"vo", "vo of traverse '" + traverse.name + "', rig '" + rig.rig.name + "'", traverse.id.value,
                           rig.id.value, std::nullopt};
  RefuseOtherConfiguration(store, target, config, first_todo > 0);
  if (first_todo == frames.size()) return summary;

  // Starting point: the traverse's initial pose, or a resume. VO is sequential: the tracker's state
  // after the last stored frame is its keyframe K (the last frame itself when it became one) and the
  // frames matched against K since. A resume re-processes K..last with a fresh tracker anchored on
  // K's stored pose, so the frames after it are matched against the same keyframe as in an
  // uninterrupted run; K's stored covariance is carried forward by the adjoint of the new motion.
  Rigid3d T_site_body_start = InitialPoseOf(frames.front(), options.initial_pose);
  store::Covariance6d covariance_start = store::Covariance6d::Zero();
  // The rover's own motion estimate between consecutive frames, from their prior poses.
  auto odometry_step = [&](std::size_t i) -> std::optional<Rigid3d> {
    if (!options.odometry_prior || i == 0 || !frames[i - 1].T_site_body_prior || !frames[i].T_site_body_prior)
      return std::nullopt;
    return frames[i - 1].T_site_body_prior->inverse() * *frames[i].T_site_body_prior;
  };
  std::size_t index_offset = first_todo;  // the first frame the tracker sees
  if (first_todo > 0) {
    const store::VoFrameRecord last = *store::FindVoFrame(store, frames[first_todo - 1].id);
    index_offset = first_todo - 1;
    if (!last.is_keyframe && last.keyframe_frame_id) {
      for (std::size_t i = 0; i + 1 < first_todo; ++i)
        if (frames[i].id == *last.keyframe_frame_id) index_offset = i;
    }
    const store::VoFrameRecord key = *store::FindVoFrame(store, frames[index_offset].id);
    T_site_body_start = key.T_site_body;
    covariance_start = key.covariance_site_body;
  }
  vo::StereoOdometry odometry(rig.rig, vo_options, T_site_body_start);
  const StereoRectifier rectifier(rig.rig);  // CAHV-family rigs: the linearized pair (000 section 4 wants rows aligned)
  Rigid3d T_stored_instance = Rigid3d::Identity();  // stored pose of the last primed frame / re-estimate
  for (std::size_t i = index_offset; i < first_todo; ++i) {
    const GrayPair pair = LoadPair(store, frames[i].id, rectifier);
    const vo::FrameResult result =
        odometry.ProcessFrame(pair.left, pair.right, frames[i].timestamp_s, odometry_step(i));
    if (i + 1 == first_todo) {
      const Rigid3d stored = store::FindVoFrame(store, frames[i].id)->T_site_body;
      T_stored_instance = stored * result.T_site_body.inverse();
    }
  }
  if (first_todo > 0) {
    const store::VoFrameRecord last = *store::FindVoFrame(store, frames[first_todo - 1].id);
    odometry.SetMotionPrior(last.motion_valid ? std::optional<Rigid3d>(last.T_prev_curr) : std::nullopt);
  }

  std::optional<Progress> progress;
  if (options.show_progress) progress.emplace("vo " + rig.rig.name, frames.size() - first_todo);
  std::size_t next = first_todo;
  while (next < frames.size()) {
    // A batch is computed first and written in one transaction afterwards, so that writers side by
    // side on a PostgreSQL store (rovernav batch) compute in parallel while their writes take turns.
    const std::size_t batch_first = next;
    std::vector<store::VoFrameRecord> records;
    std::vector<store::WorkloadCounters> counters;
    const std::size_t end = std::min(frames.size(), next + static_cast<std::size_t>(options.batch_frames));
    for (; next < end; ++next) {
      const GrayPair pair = LoadPair(store, frames[next].id, rectifier);
      const vo::FrameResult result =
          odometry.ProcessFrame(pair.left, pair.right, frames[next].timestamp_s, odometry_step(next));
      store::VoFrameRecord record;
      record.frame_id = frames[next].id;
      record.keypoints_left = PackKeypoints(result.keypoints_left);
      record.keypoints_right = PackKeypoints(result.keypoints_right);
      record.descriptors_left = PackDescriptors(result.descriptors_left);
      record.descriptors_right = PackDescriptors(result.descriptors_right);
      record.stereo_matches = result.stereo_matches;
      record.temporal_matches_left = result.temporal_matches_left;
      record.temporal_matches_right = result.temporal_matches_right;
      record.circular_matches = result.circular_matches;
      record.inliers = result.inliers;
      record.rms_reprojection_px = result.rms_reprojection_px;
      record.motion_valid = result.motion_valid;
      record.is_keyframe = result.is_keyframe;
      const std::size_t keyframe_position = static_cast<std::size_t>(result.keyframe_index) + index_offset;
      if (keyframe_position < frames.size()) record.keyframe_frame_id = frames[keyframe_position].id;
      record.T_prev_curr = result.T_prev_curr;
      record.covariance_prev_curr = result.covariance_prev_curr;
      record.T_site_body = T_stored_instance * result.T_site_body;
      // Right perturbation: T_k = T_start * T_start_k, so the start's uncertainty maps by Ad(T_start_k^-1).
      const Rigid3d T_k_start = record.T_site_body.inverse() * T_site_body_start;
      const vo::Matrix6d adjoint = vo::Adjoint(T_k_start);
      record.covariance_site_body = adjoint * covariance_start * adjoint.transpose() + result.covariance_site_body;
      record.message = result.message;
      records.push_back(std::move(record));
      counters.push_back(CountersOf(result.workload));
      if (progress) progress->Advance();
    }
    store::Transaction transaction(store.db());
    if (batch_first == first_todo) RecordStageRun(store, target, config, options.restart);
    for (std::size_t k = 0; k < records.size(); ++k) {
      store::InsertVoFrame(store, records[k]);
      store::InsertWorkloadCounters(store, records[k].frame_id, "vo", counters[k]);
      ++summary.frames_processed;
      if (batch_first + k > 0 && !records[k].motion_valid) ++summary.frames_lost;
    }
    transaction.Commit();
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace rovernav::pipeline
