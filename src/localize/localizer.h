#pragma once
// Localization of a traverse on an orbital tile (issue 9; seed 002 section 5): windowed
// association that does not trust the prior, a verification and a decision, then the Ceres
// refinement of poses, landmarks and alignment with marginal covariances.
#include "localize/types.h"

namespace rovernav::localize {

// Throws InputError for invalid options or inconsistent input (an observation naming a keyframe
// that does not exist, no keyframes). Never throws for weak evidence: that is not_localized.
LocalizationResult Localize(const LocalizationInput& input, const LocalizeOptions& options);

}  // namespace rovernav::localize
