#include "pipeline/pose_source.h"

#include <optional>

#include "core/error.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {

PlacedPose PoseOf(store::Store& store, const store::FrameInfo& frame, PoseSource choice) {
  if (choice == PoseSource::kAuto || choice == PoseSource::kVo) {
    // VO runs on the localization rig: take the VO pose of any frame at the same time.
    std::optional<store::FrameId> vo_frame;
    {
      auto s = store.db().Cached(
          "SELECT v.frame_id FROM vo_frames v JOIN frames f USING (frame_id) WHERE f.traverse_id = ? AND "
          "f.timestamp_s = ? ORDER BY v.frame_id LIMIT 1");
      s->Bind(1, frame.traverse_id.value).Bind(2, frame.timestamp_s);
      if (s->Step()) vo_frame = store::FrameId{s->Int(0)};
    }
    if (vo_frame) return {store::FindVoFrame(store, *vo_frame)->T_site_body, "vo"};
    if (choice == PoseSource::kVo) {
      throw InputError(store.db().path() + ": no VO pose at timestamp_s " + std::to_string(frame.timestamp_s) +
                       "; run rovernav vo first or choose another --pose");
    }
  }
  if ((choice == PoseSource::kAuto || choice == PoseSource::kPrior) && frame.T_site_body_prior) {
    return {*frame.T_site_body_prior, "prior"};
  }
  if ((choice == PoseSource::kAuto || choice == PoseSource::kTruth) && frame.T_site_body_truth) {
    return {*frame.T_site_body_truth, "truth"};
  }
  throw InputError(store.db().path() + ": frame " + std::to_string(frame.id.value) + " has no pose of the requested source");
}

PoseSource ParsePoseSource(const std::string& name) {
  if (name == "auto") return PoseSource::kAuto;
  if (name == "vo") return PoseSource::kVo;
  if (name == "prior") return PoseSource::kPrior;
  if (name == "truth") return PoseSource::kTruth;
  throw InputError("--pose: '" + name + "' is not one of auto, vo, prior, truth");
}

}  // namespace rovernav::pipeline
