// The derate effect: a shared factor on the maximum-climb thrust.
#include <gtest/gtest.h>

#include "effect_test_util.h"

namespace ste::model {
namespace {
using namespace test_support;

TEST(DerateEffect, ScalesTheThrustOfTheEnergyBalance) {
  const StepAero<double> s = PlainStep().Aero();
  const double base = EffectDeltaCd(effects::Derate(), {{1.0}}, {});
  EXPECT_NEAR(base, s.delta_cd(), 1e-12);
  // thrust f T: Delta C_D changes by (f - 1) T / (q S).
  EXPECT_NEAR(EffectDeltaCd(effects::Derate(), {{0.9}}, {}) - base, -0.1 * s.thrust_N / s.qs_N, 1e-12);
  ExpectEffectGradientOk(effects::Derate(), {{0.93}}, {});
}

TEST(DerateEffect, IsOneSharedParameterOfTheThrustFamily) {
  const Effect& e = *effects::Derate();
  ASSERT_EQ(e.blocks().size(), 1u);
  EXPECT_FALSE(e.blocks()[0].per_flight);
  EXPECT_LE(e.blocks()[0].prior.upper, 1.3);
  EXPECT_EQ(e.added_shared_parameters(), 1);
  EXPECT_EQ(e.family(), &kThrustAndMassFamily);
}

}  // namespace
}  // namespace ste::model
