// The fuel-burn effect: a factor on the ICAO fuel flow the mass loses.
#include <gtest/gtest.h>

#include "effect_test_util.h"
#include "ste/trajectory/flight.h"

namespace ste::model {
namespace {
using namespace test_support;

TEST(FuelBurnEffect, TheMassLosesTheFactorTimesTheBurn) {
  KinematicStepData d;
  d.burned_kg = 500;
  const PlainStep p;
  const StepAero<double> light = p.Aero(p.m - 2 * 500.0, p.vs, p.tau);
  EXPECT_NEAR(EffectDeltaCd(effects::FuelBurn(), {{2.0}}, d), light.delta_cd(), 1e-12);
  ExpectEffectGradientOk(effects::FuelBurn(), {{1.3}}, d);
}

TEST(FuelBurnEffect, ScalesTheIcaoFlowWhateverTheBaseModelBurns) {
  trajectory::FlightSeries f;
  KinematicStepData d;
  d.burned_kg = 0.0;  // a base model without fuel burn
  effects::FuelBurn()->PrepareStep({f, 3, 812.5}, &d);
  EXPECT_EQ(d.burned_kg, 812.5);
}

}  // namespace
}  // namespace ste::model
