// The bank effect: the load factor of turns from the track rate.
#include <gtest/gtest.h>

#include <cmath>

#include "effect_test_util.h"
#include "ste/physics/constants.h"
#include "ste/trajectory/flight.h"

namespace ste::model {
namespace {
using namespace test_support;

trajectory::FlightSeries Turning(double rate_radps) {
  trajectory::FlightSeries f;
  f.time_s = {0, 1, 2, 3, 4};
  f.tas_mps.assign(5, 150.0);
  f.track_rate_radps.assign(5, rate_radps);
  return f;
}

TEST(BankEffect, LoadFactorOfACoordinatedTurn) {
  // 3 deg/s at 150 m/s: tan(bank) = V psi' / g.
  const double rate = 3.0 * M_PI / 180.0, tan_bank = 150.0 * rate / physics::kG0_mps2;
  KinematicStepData d;
  effects::Bank()->PrepareStep({Turning(rate), 2, 0.0}, &d);
  EXPECT_NEAR(d.load_factor, 1.0 / std::cos(std::atan(tan_bank)), 1e-12);
}

TEST(BankEffect, TheInducedDragScalesWithTheLoadFactorSquared) {
  const StepAero<double> s = PlainStep().Aero();
  const double k = physics::InducedDragFactor(PlainStep().e, A320Context().aspect_ratio);
  KinematicStepData d;
  d.load_factor = 1.2;
  EXPECT_NEAR(EffectDeltaCd(effects::Bank(), {}, d) - s.delta_cd(), -k * s.cl * s.cl * (1.44 - 1.0), 1e-12);
}

TEST(BankEffect, NoTurnsNoMarkAndARollColumnMakesItMoot) {
  const Effect& e = *effects::Bank();
  EXPECT_FALSE(e.NoMarkPossible({Turning(0.001)}).empty());
  EXPECT_TRUE(e.NoMarkPossible({Turning(0.001), Turning(0.05)}).empty());
  trajectory::FlightSeries rolled = Turning(0.05);
  rolled.load_factor.assign(5, 1.0);
  EXPECT_FALSE(e.AppliesTo(rolled));
  EXPECT_TRUE(e.blocks().empty());
}

}  // namespace
}  // namespace ste::model
