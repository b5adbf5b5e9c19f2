// The effect-extended kinematic residuals: with no effect they equal the base
// residual; each effect's physics against a hand-derived relation; Jacobians
// against central differences.
#include "ste/model/effect_residuals.h"

#include <gtest/gtest.h>

#include "gradient_check_util.h"
#include "ste/aircraft/aircraft_db.h"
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
    EffectStepData d;
    d.step.burned_kg = 140.0;
    d.step.tau_obs_K = tau_obs;
    d.step.dT_K = 2.0;
    const double base = EvaluateCost(KinematicDragResidual::Create(ctx, 0.005, 1.0, 140.0, tau_obs, 2.0), kBase);
    const double ext = EvaluateCost(KinematicEffectDragResidual::Create(ctx, 0.005, 1.0, {}, d), kBase);
    EXPECT_EQ(ext, base);  // the same step kernel with modifiers that change nothing, exactly
  }
}

// Each effect moves Delta C_D by the amount its physics says, computed here
// from the base step quantities (EvaluateStep) independently of the functor.
TEST(KinematicEffectDragResidual, EachEffectShiftsDeltaCdAsDerived) {
  const AeroContext ctx = A320Context();
  const double h = 3000, v = 150.2, vs = 10.0, a = 0.25, m = 65000, cd0 = 0.024, e = 0.9, sigma = 0.005;
  const double tau = physics::IsaAtmosphere::Temperature(h, 0.0);
  const double gamma = std::asin(vs / v);
  const StepAero<double> s = EvaluateStep(ctx, cd0, e, m, v, a, vs, tau, h, gamma);
  const double k = physics::InducedDragFactor(e, ctx.aspect_ratio);
  auto run = [&](EffectSlots slots, EffectStepData d, std::vector<std::vector<double>> extra) {
    std::vector<std::vector<double>> b = kBase;
    for (auto& x : extra) b.push_back(x);
    return EvaluateCost(KinematicEffectDragResidual::Create(ctx, sigma, 1.0, slots, d), b) * sigma;
  };
  EffectStepData none;
  const double base = run({}, none, {});
  EXPECT_NEAR(base, s.delta_cd(), 1e-12);
  // Derate: thrust f T -> Delta C_D changes by (f - 1) T / (q S).
  EffectSlots sl;
  sl.thrust_factor = 5;
  EXPECT_NEAR(run(sl, none, {{0.9}}) - base, -0.1 * s.thrust_N / s.qs_N, 1e-12);
  // Flaps well below the retraction altitude: C_D0 + dC_D0 (the step weight is 1 - 1e-28).
  EffectStepData low = none;
  low.flap_alt_m = 5000;
  sl = {};
  sl.flap_dcd0 = 5;
  EXPECT_NEAR(run(sl, low, {{0.02}}) - base, -0.02, 1e-12);
  // Bank: C_L scales with n, the induced term with n^2.
  EffectStepData bank = none;
  bank.step.load_factor = 1.2;
  EXPECT_NEAR(run({}, bank, {}) - base, -k * s.cl * s.cl * (1.44 - 1.0), 1e-12);
  // Fuel: mass m - c burned.
  EffectStepData fuel = none;
  fuel.step.burned_kg = 500;
  sl = {};
  sl.fuel_factor = 5;
  const StepAero<double> s_light = EvaluateStep(ctx, cd0, e, m - 2 * 500.0, v, a, vs, tau, h, gamma);
  EXPECT_NEAR(run(sl, fuel, {{2.0}}), s_light.delta_cd(), 1e-12);
  // Temperature: dT enters tau (density, Mach, thrust) and the geometric climb rate, which
  // is VS (tau + dT) / tau in air dT warmer than standard.
  sl = {};
  sl.delta_t = 5;
  const double vs_warm = vs * (tau + 12.0) / tau;
  const StepAero<double> s_warm = EvaluateStep(ctx, cd0, e, m, v, a, vs_warm, tau + 12.0, h, std::asin(vs_warm / v));
  EXPECT_NEAR(run(sl, none, {{12.0}}), s_warm.delta_cd(), 1e-12);
  // Wave drag: 20 (M - M_cr)^4 above M_cr, nothing below.
  sl = {};
  sl.critical_mach = 5;
  const double mach = v / physics::SpeedOfSoundFromTemperature(tau);
  EXPECT_NEAR(run(sl, none, {{mach - 0.05}}) - base, -20.0 * std::pow(0.05, 4), 1e-14);
  EXPECT_NEAR(run(sl, none, {{mach + 0.05}}) - base, 0.0, 1e-15);
}

TEST(KinematicEffectDragResidual, GradientWithAllEffects) {
  const AeroContext ctx = A320Context();
  EffectSlots sl;
  sl.thrust_factor = 5;
  sl.flap_dcd0 = 6;
  sl.fuel_factor = 7;
  sl.critical_mach = 8;
  sl.delta_t = 9;
  EffectStepData d;
  d.step.burned_kg = 300;
  d.step.load_factor = 1.05;
  d.flap_alt_m = 3010;  // inside the flap step
  auto blocks = kBase;
  for (double x : {0.95, 0.01, 1.2, 0.40, 4.0}) blocks.push_back({x});
  ExpectGradientOk(KinematicEffectDragResidual::Create(ctx, 0.005, 1.0, sl, d), blocks);
}

TEST(WindSpeedObservation, GroundspeedIsAirspeedPlusWindProfile) {
  const double r = EvaluateCost(WindSpeedObservation::Create(170.0, 1.0), {{3048.0, 150.0}, {5.0, 12.0}});
  EXPECT_NEAR(r, 150.0 + 5.0 + 12.0 - 170.0, 1e-12);
  ExpectGradientOk(WindSpeedObservation::Create(170.0, 1.0), {{3000.0, 150.0}, {5.0, 12.0}});
}

}  // namespace
}  // namespace ste::model
