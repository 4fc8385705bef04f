#pragma once
// The typed configuration (core/config.h) of the feature options: key, unit, range, meaning.
#include "core/config.h"
#include "features/corner_selection.h"
#include "features/harris.h"
#include "features/matcher.h"
#include "features/upright_sift.h"

namespace rovernav::features {

void Visit(config::Visitor& v, HarrisOptions& o);
void Visit(config::Visitor& v, CornerSelectionOptions& o);
void Visit(config::Visitor& v, UprightSiftOptions& o);
void Visit(config::Visitor& v, MatcherOptions& o);

}  // namespace rovernav::features
