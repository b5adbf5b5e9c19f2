// The config effect: a flap Delta C_D0 below the retraction altitude.
#include <gtest/gtest.h>

#include "effect_test_util.h"
#include "ste/trajectory/flight.h"

namespace ste::model {
namespace {
using namespace test_support;

TEST(ConfigEffect, AddsTheFlapDragBelowTheRetractionAndNoneAbove) {
  const double base = PlainStep().Aero().delta_cd();
  // Well below the retraction altitude the step weight is 1 - 1e-28: C_D0 + dC_D0.
  EXPECT_NEAR(EffectDeltaCd(effects::Config(), {{0.02}}, {}, {5000.0}) - base, -0.02, 1e-12);
  // Well above it the flaps are in.
  EXPECT_NEAR(EffectDeltaCd(effects::Config(), {{0.02}}, {}, {1000.0}) - base, 0.0, 1e-12);
  // At the retraction altitude itself, half the step.
  EXPECT_NEAR(EffectDeltaCd(effects::Config(), {{0.02}}, {}, {3000.0}) - base, -0.01, 1e-12);
  ExpectEffectGradientOk(effects::Config(), {{0.01}}, {}, {3010.0});  // inside the step
}

// A climb at 5 m/s from 900 m, 1 s steps, accelerating at `accel` from step
// `start` on (and at 0.5 m/s^2 for `wobble_steps` steps at step 30).
trajectory::FlightSeries Climb(int n, int start, double accel, int wobble_steps = 0) {
  trajectory::FlightSeries f;
  f.dt_s = 1.0;
  for (int t = 0; t < n; ++t) {
    f.time_s.push_back(t);
    f.altitude_m.push_back(900.0 + 5.0 * t);
    f.accel_mps2.push_back(t >= start ? accel : (t >= 30 && t < 30 + wobble_steps ? 0.5 : 0.0));
    f.tas_mps.push_back(130.0);
  }
  return f;
}

// Where the flaps retract on a flight (its flight constant).
double RetractionAltitude(const trajectory::FlightSeries& f, bool at_acceleration) {
  ModelOptions o;
  o.effects.config_at_acceleration = at_acceleration;
  const std::vector<double> c = effects::Config()->FlightConstants(f, o);
  EXPECT_EQ(c.size(), 1u);
  return c.at(0);
}

TEST(ConfigEffect, RetractsAtTheOptionsAltitudeUnlessItFollowsTheAcceleration) {
  EXPECT_EQ(RetractionAltitude(Climb(400, 120, 0.4), false), ModelOptions{}.effects.config_alt_m);
  EXPECT_TRUE(effects::Config()->has_alternative_form());
  EXPECT_NE(effects::Config()->FormNote(true), effects::Config()->FormNote(false));
}

// At the start of the first sustained acceleration below 6,000 ft, not at a
// brief speed wobble.
TEST(ConfigEffect, FollowsTheFirstSustainedAcceleration) {
  EXPECT_DOUBLE_EQ(RetractionAltitude(Climb(400, 120, 0.4), true), 900.0 + 5.0 * 120);
  // A 5-step wobble at 0.5 m/s^2 averages 0.125 over 20 s: not an acceleration.
  EXPECT_DOUBLE_EQ(RetractionAltitude(Climb(400, 120, 0.4, 5), true), 900.0 + 5.0 * 120);
}

// At the options' altitude for a flight that accelerates only higher up or not at all.
TEST(ConfigEffect, FallsBackWithoutAnAccelerationBelow6000Ft) {
  const double fallback = ModelOptions{}.effects.config_alt_m;
  EXPECT_DOUBLE_EQ(RetractionAltitude(Climb(400, 1000, 0.4), true), fallback);  // never accelerates
  // Accelerating from step 300 (2,400 m, 7,900 ft): above the clean-up altitude.
  EXPECT_DOUBLE_EQ(RetractionAltitude(Climb(400, 300, 0.4), true), fallback);
  EXPECT_DOUBLE_EQ(RetractionAltitude(Climb(10, 0, 0.4), true), fallback);      // shorter than 20 s
}

}  // namespace
}  // namespace ste::model
