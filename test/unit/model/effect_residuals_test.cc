// The effect-extended kinematic residuals: with no effect they equal the base
// residual; each effect's physics against a hand-derived relation; Jacobians
// against central differences.
#include "ste/model/effect_residuals.h"

#include <gtest/gtest.h>

#include "gradient_check_util.h"
#include "ste/aircraft/aircraft_db.h"
#include "ste/model/effect_registry.h"
#include "ste/model/ste_model.h"

namespace ste::model {
namespace {
using test_support::A320Context;
using test_support::ExpectGradientOk;
using test_support::EvaluateCost;



const std::vector<std::vector<double>> kBase = {{0.024, 0.9}, {65000}, {2990, 150.0}, {3000, 150.2}, {3010, 150.5}};

TEST(KinematicEffectDragResidual, EqualsBaseResidualWithoutEffects) {
  const AeroContext ctx = A320Context();
  for (double tau_obs : {-1.0, 270.0}) {
    KinematicStepData d;
    d.burned_kg = 140.0;
    d.tau_obs_K = tau_obs;
    d.dT_K = 2.0;
    const double base = EvaluateCost(KinematicDragResidual::Create(ctx, 0.005, 1.0, 140.0, tau_obs, 2.0), kBase);
    const double ext = EvaluateCost(KinematicEffectDragResidual::Create(ctx, 0.005, 1.0, {}, d, {}), kBase);
    EXPECT_EQ(ext, base);  // the same step kernel with modifiers that change nothing, exactly
  }
}

// Every registered effect that extends the step at once, each reading its own
// blocks and constants from the shared list (one effect's physics each is
// tested beside it, test/unit/effects/).
TEST(KinematicEffectDragResidual, GradientWithAllEffects) {
  EffectStepHooks hooks;
  std::vector<int> sizes;
  auto blocks = kBase;
  const std::vector<double> start = {0.95, 0.01, 1.2, 0.40, 4.0};
  size_t next = 0;
  for (EffectId id : AllEffectIds()) {
    if (!id->extends_the_model()) continue;
    EffectHook h;
    h.effect = &*id;
    h.first_constant = static_cast<int>(hooks.constants.size());
    const size_t n_constants = id->FlightConstants({}, {}).size();
    hooks.constants.insert(hooks.constants.end(), n_constants, 3010.0);  // the flaps retract inside this step
    for (const EffectBlock& b : id->blocks()) {
      if (!b.in_step) continue;
      h.slots.push_back(static_cast<int>(blocks.size()));
      blocks.push_back({start.at(next++)});
      sizes.push_back(b.size);
    }
    hooks.hooks.push_back(h);
  }
  ASSERT_EQ(next, start.size());  // derate, temperature, config, fuelburn, compressibility
  KinematicStepData d;
  d.burned_kg = 300;
  d.load_factor = 1.05;
  ExpectGradientOk(KinematicEffectDragResidual::Create(A320Context(), 0.005, 1.0, hooks, d, sizes), blocks);
}

TEST(WindSpeedObservation, GroundspeedIsAirspeedPlusWindProfile) {
  const double r = EvaluateCost(WindSpeedObservation::Create(170.0, 1.0), {{3048.0, 150.0}, {5.0, 12.0}});
  EXPECT_NEAR(r, 150.0 + 5.0 + 12.0 - 170.0, 1e-12);
  ExpectGradientOk(WindSpeedObservation::Create(170.0, 1.0), {{3000.0, 150.0}, {5.0, 12.0}});
}

}  // namespace
}  // namespace ste::model
