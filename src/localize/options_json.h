#pragma once
// The typed configuration (core/config.h) of global localization.
#include "core/config.h"
#include "localize/types.h"

namespace rovernav::localize {

void Visit(config::Visitor& v, LocalizeOptions& o);

}  // namespace rovernav::localize
