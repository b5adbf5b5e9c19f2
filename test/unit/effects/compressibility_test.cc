// The compressibility effect: Lock's wave drag above a critical Mach.
#include <gtest/gtest.h>

#include <cmath>

#include "effect_test_util.h"

namespace ste::model {
namespace {
using namespace test_support;

TEST(CompressibilityEffect, AddsLocksWaveDragAboveTheCriticalMachOnly) {
  const PlainStep p;
  const double base = p.Aero().delta_cd();
  const double mach = p.v / physics::SpeedOfSoundFromTemperature(p.tau);
  EXPECT_NEAR(EffectDeltaCd(effects::Compressibility(), {{mach - 0.05}}, {}) - base, -20.0 * std::pow(0.05, 4), 1e-14);
  EXPECT_NEAR(EffectDeltaCd(effects::Compressibility(), {{mach + 0.05}}, {}) - base, 0.0, 1e-15);
  ExpectEffectGradientOk(effects::Compressibility(), {{mach - 0.1}}, {});
}

}  // namespace
}  // namespace ste::model
