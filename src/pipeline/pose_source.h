#pragma once
// Which rover pose places a frame's measurements in the site frame: VO (rovernav vo, any rig at
// the same timestamp), the ingested prior, or the simulator's truth. Shared by map and hazard.
#include <string>

#include "geometry/transform.h"
#include "store/store.h"

namespace rovernav::pipeline {

enum class PoseSource { kAuto, kVo, kPrior, kTruth };

struct PlacedPose {
  Rigid3d T_site_body = Rigid3d::Identity();
  std::string source;  // "vo", "prior" or "truth"
};

// kAuto: VO when stored, else the prior, else the truth. InputError naming the store when the
// requested source has no pose for the frame (for kVo: "run rovernav vo first").
PlacedPose PoseOf(store::Store& store, const store::FrameInfo& frame, PoseSource choice);

// "auto", "vo", "prior", "truth" (the CLIs' --pose values); InputError otherwise.
PoseSource ParsePoseSource(const std::string& name);

}  // namespace rovernav::pipeline
