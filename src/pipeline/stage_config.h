#pragma once
// The configuration of each stage command (issue 26): the tuning keys of its run options, as
// `rovernav STAGE --config FILE.json` reads them and `--dump-config` prints them
// (docs/config.md lists every key). Operational settings (store, traverse, rig, frames, pose
// source, restart, model, overlay, output) are command-line flags and not keys.
#include "core/config.h"
#include "core/config_json.h"
#include "pipeline/hazard_stage.h"
#include "pipeline/localize_stage.h"
#include "pipeline/map_stage.h"
#include "pipeline/roi_stage.h"
#include "pipeline/vo_stage.h"

namespace rovernav::pipeline {

// `rovernav roi` configures both sides in one object: {"orbital": {...}, "rover": {...}}.
struct RoiConfig {
  OrbitalRoiRunOptions orbital;
  RoverRoiRunOptions rover;
};

void Visit(config::Visitor& v, VoRunOptions& o);
void Visit(config::Visitor& v, MapRunOptions& o);
void Visit(config::Visitor& v, HazardRunOptions& o);
void Visit(config::Visitor& v, OrbitalRoiRunOptions& o);
void Visit(config::Visitor& v, RoverRoiRunOptions& o);
void Visit(config::Visitor& v, RoiConfig& o);
void Visit(config::Visitor& v, LocalizeRunOptions& o);

}  // namespace rovernav::pipeline
