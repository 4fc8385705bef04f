#pragma once
// The typed configuration (core/config.h) of the obstacle detector and the occupancy grid
// (001_e93c7ad28761889e.txt section 2).
#include "core/config.h"
#include "hazard/obstacle_detector.h"
#include "hazard/occupancy_grid.h"
#include "hazard/segmentation.h"

namespace rovernav::hazard {

void Visit(config::Visitor& v, ChannelOptions& o);
void Visit(config::Visitor& v, SegmentationOptions& o);
void Visit(config::Visitor& v, DetectorOptions::Matching& o);
void Visit(config::Visitor& v, DetectorOptions::Corners& o);
void Visit(config::Visitor& v, DetectorOptions::Dense& o);
void Visit(config::Visitor& v, DetectorOptions::Clusters& o);
void Visit(config::Visitor& v, DetectorOptions::Candidates& o);
void Visit(config::Visitor& v, DetectorOptions& o);
// The grid's geometry (origin, size) is set from the traverse, so only its thresholds and model are keys.
void Visit(config::Visitor& v, GridOptions& o);

}  // namespace rovernav::hazard
