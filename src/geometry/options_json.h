#pragma once
// The typed configuration (core/config.h) of ICP.
#include "core/config.h"
#include "geometry/icp.h"

namespace rovernav {

void Visit(config::Visitor& v, IcpOptions& o);

}  // namespace rovernav
