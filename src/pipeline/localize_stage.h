#pragma once
// `rovernav localize`: the traverse's VO keyframes and rover landmarks (rovernav vo, rovernav roi on
// the traverse) against an orbital tile's ROIs (rovernav roi on the tile); stores the run with its
// decision and evidence and, when localized, the georeferenced keyframes, landmarks and ties.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "localize/types.h"
#include "store/store.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {

struct LocalizeRunOptions {
  std::string traverse;              // empty: the store's only traverse
  std::string rig;                   // whose VO keyframes and rover ROIs are used; empty: the primary rig
  std::int64_t tile_id = 0;          // the orthoimage tile (required)
  // A 0.7 m association gate, chosen on the tuning traverses (docs/experiments.md, "End to end on
  // simulated traverses"): the 1.0 m of the library's default admits more wrong ties.
  localize::LocalizeOptions localize = [] {
    localize::LocalizeOptions l;
    l.gate_m = 0.7;
    return l;
  }();
  double observation_sigma_px = 1.0; // of a rover ROI's stereo centroid, in u, v and disparity
  // Between keyframes VO did not chain (tracking lost): the motion from the absolute poses with
  // this (large) uncertainty per axis.
  double gap_sigma_m = 1.0, gap_sigma_deg = 3.0;
  // Experiments: displace the prior (what VO placed) by a yaw about the first keyframe and a
  // horizontal shift (east, north), as a wrong initial pose would, to test that the association
  // recovers; the truth and the stored VO poses are untouched.
  double prior_offset_east_m = 0, prior_offset_north_m = 0, prior_offset_deg = 0;
  // Landmarks smaller than this are not used: the orbital detector keeps blobs of 0.5 m and more
  // (2 px at 0.25 m/px), so smaller rover rocks have no counterpart and only dilute the ties.
  double min_landmark_size_m = 0.5;
  // VO's relative-pose sigmas are multiplied by these, per axis (wx wy wz vx vy vz of the right
  // perturbation), before they weigh the VO factors: C' = D C D. VO's normal-equation covariance
  // takes its triangulated points as exact; on simulated traverses (rocky 200 m seed 1, rocky
  // 100 m seeds 201 and 205, atacama 200 m seed 1) its keyframe steps erred by these many of their
  // sigmas rms, per axis (docs/accuracy.md). All 1: as stored.
  std::array<double, 6> vo_sigma_scale = {1.8, 2.0, 2.6, 4.3, 3.6, 2.6};
  std::string Validate() const;      // empty when valid
};

struct LocalizeRunSummary {
  std::int64_t run_id = 0;
  std::string decision, reason;
  int keyframes = 0, landmarks = 0, observations = 0, rois = 0, ties = 0;
  int rejected_landmarks = 0;  // every observation beyond the robust loss: no position (localized runs)
  double association_s = 0, solve_s = 0;
};

LocalizeRunSummary RunLocalization(store::Store& store, const LocalizeRunOptions& options);

// The VO keyframes localization uses, in traverse order (frames of the rig with a vo_frames row
// flagged as a keyframe; all VO frames when none is flagged).
struct KeyframeRow {
  store::FrameInfo frame;
  store::VoFrameRecord vo;
};
std::vector<KeyframeRow> LocalizationKeyframes(store::Store& store, const store::TraverseRecord& traverse,
                                               const store::RigRecord& rig);

}  // namespace rovernav::pipeline
