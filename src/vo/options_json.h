#pragma once
// The typed configuration (core/config.h) of stereo visual odometry (000 section 3.2).
#include "core/config.h"
#include "vo/motion_estimation.h"
#include "vo/stereo_odometry.h"

namespace rovernav::vo {

void Visit(config::Visitor& v, MotionOptions& o);
void Visit(config::Visitor& v, StereoOdometryOptions& o);

}  // namespace rovernav::vo
