// The temperature effect: a per-flight ISA deviation.
#include <gtest/gtest.h>

#include "effect_test_util.h"
#include "ste/trajectory/flight.h"

namespace ste::model {
namespace {
using namespace test_support;

TEST(TemperatureEffect, WarmsTheAirAndTheGeometricClimbRate) {
  // dT enters tau (density, Mach, thrust) and the geometric climb rate, which
  // is VS (tau + dT) / tau in air dT warmer than standard.
  const PlainStep p;
  const double vs_warm = p.vs * (p.tau + 12.0) / p.tau;
  EXPECT_NEAR(EffectDeltaCd(effects::Temperature(), {{12.0}}, {}), p.Aero(p.m, vs_warm, p.tau + 12.0).delta_cd(),
              1e-12);
  ExpectEffectGradientOk(effects::Temperature(), {{4.0}}, {});
}

TEST(TemperatureEffect, IsPerFlightAndOnlyWithoutATemperatureColumn) {
  const Effect& e = *effects::Temperature();
  trajectory::FlightSeries f;
  f.altitude_m.assign(5, 1000.0);
  EXPECT_TRUE(e.AppliesTo(f));
  EXPECT_EQ(e.added_flight_parameters(f), 1);
  f.temperature_obs_K.assign(5, 280.0);
  EXPECT_FALSE(e.AppliesTo(f));
  EXPECT_EQ(e.added_flight_parameters(f), 0);
  EXPECT_EQ(e.added_shared_parameters(), 0);
  EXPECT_FALSE(e.NotIdentifiable().empty());
}

}  // namespace
}  // namespace ste::model
