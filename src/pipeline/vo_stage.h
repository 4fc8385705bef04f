#pragma once
// `rovernav vo`: runs SPARTAN's stereo VO over a traverse's stored frames of one rig and stores,
// per frame, keypoints, descriptors, match counts, poses with covariance and workload counters.
#include <optional>
#include <string>

#include "pipeline/sol_range.h"
#include "store/store.h"
#include "vo/stereo_odometry.h"

namespace rovernav::pipeline {

enum class InitialPose { kPrior, kTruth, kIdentity };

struct VoRunOptions {
  std::string traverse;           // empty: the store's only traverse
  std::string rig;                // empty: the traverse's primary rig
  bool restart = false;           // drop stored VO rows and recompute from the first frame
  std::optional<SolRange> sol;    // only these sols' frames, each sol from the prior pose of its first frame (docs/cli.md)
  vo::StereoOdometryOptions odometry;  // the tracker (its keys: docs/config.md; KITTI's profile: datasets/profiles/kitti.json)
  bool odometry_prior = true;     // predict each step with the frames' wheel-odometry/IMU prior poses
  InitialPose initial_pose = InitialPose::kPrior;  // pose of the first frame (falls back to truth, identity)
  bool show_progress = true;
  int batch_frames = 16;          // frames per transaction
};

struct VoRunSummary {
  int frames_total = 0;
  int frames_processed = 0;
  int frames_already_done = 0;
  int frames_lost = 0;            // motion not valid after the first frame
  double seconds = 0;
};

VoRunSummary RunVisualOdometry(store::Store& store, const VoRunOptions& options);

}  // namespace rovernav::pipeline
