// The priors of the candidate effects' parameters (ModelOptions::effects):
// one table for the model builder, the diagnosis's reports of how far a
// parameter moved (gap::PriorDistance) and the documentation (docs/model.md).
#pragma once

#include <limits>

namespace ste::model {

// Normal(mean, sd) within [lower, upper].
struct EffectPrior {
  const char* name;
  double mean, sd, lower, upper;
};
inline constexpr EffectPrior kThrustFactorPrior{"thrust_factor", 1.0, 0.1, 0.5, 1.3};
inline constexpr double kNoBound = std::numeric_limits<double>::infinity();
inline constexpr EffectPrior kFlapDcd0Prior{"flap_dcd0", 0.0, 0.05, 0.0, kNoBound};
inline constexpr EffectPrior kFuelFactorPrior{"fuel_factor", 1.0, 1.0, 0.0, 5.0};
inline constexpr EffectPrior kCriticalMachPrior{"critical_mach", 0.75, 0.05, 0.3, 1.0};
inline constexpr EffectPrior kDeltaTPrior{"dT_K", 0.0, 10.0, -40.0, 40.0};
inline constexpr EffectPrior kWindPrior{"wind_mps", 0.0, 15.0, -kNoBound, kNoBound};  // w0 and w1

}  // namespace ste::model
