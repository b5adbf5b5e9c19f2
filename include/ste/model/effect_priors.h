// The form of a candidate effect's prior (model/effect.h). Each effect states
// its own in its file under src/model/effects/; docs/model.md lists them.
#pragma once

#include <limits>

namespace ste::model {

// Normal(mean, sd) within [lower, upper]; `name` names the effect's block.
struct EffectPrior {
  const char* name;
  double mean, sd, lower, upper;
};
inline constexpr double kNoBound = std::numeric_limits<double>::infinity();

}  // namespace ste::model
