// The thrust effect: the base model's thrust level, sampled with a wide
// two-sided prior. Written as an effect plug-in alone (its file and this test).
#include <gtest/gtest.h>

#include <cmath>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/effect_registry.h"
#include "ste/model/kinematic_gradient.h"
#include "ste/model/ste_model.h"

namespace ste::model {
namespace {

trajectory::FlightSeries Climb(int n) {
  trajectory::FlightSeries f;
  f.file = "climb";
  f.dt_s = 4.0;
  for (int t = 0; t < n; ++t) {
    f.time_s.push_back(4.0 * t);
    f.altitude_m.push_back(1000.0 + 40.0 * t);
    f.tas_mps.push_back(140.0 + 0.2 * t);
    f.accel_mps2.push_back(0.05);
    f.vs_mps.push_back(10.0);
    f.gamma_rad.push_back(std::asin(10.0 / f.tas_mps.back()));
  }
  return f;
}

TEST(ThrustLevelEffect, WidensAHeldLevelIntoASampledTwoSidedOne) {
  ThrustLevel held;
  held.mean = 1.17;
  ThrustLevel f = held;
  effects::Thrust()->AdjustThrustLevel(&f);
  EXPECT_EQ(f.mean, 1.17);  // about the base model's level
  EXPECT_EQ(f.log_sd, kThrustCandidateLogSd);
  EXPECT_GT(f.upper, 1.0);  // two-sided, unlike a derate
  ThrustLevel wide = held;
  wide.log_sd = 0.3;
  effects::Thrust()->AdjustThrustLevel(&wide);
  EXPECT_EQ(wide.log_sd, 0.3);  // never narrower than the base's
}

TEST(ThrustLevelEffect, TheModelSamplesTheLevelAndKeepsThePlainStep) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ModelOptions o;
  o.thrust_level.mean = 1.1;
  ModelOptions candidate = o;
  candidate.effects.Add(effects::Thrust());
  EXPECT_EQ(candidate.EffectiveThrustLevel().log_sd, kThrustCandidateLogSd);
  const SteModel held = BuildSteModel(ac, {Climb(30)}, o), sampled = BuildSteModel(ac, {Climb(30)}, candidate);
  EXPECT_LT(held.thrust_level_block, 0);
  ASSERT_GE(sampled.thrust_level_block, 0);
  EXPECT_EQ(sampled.program.num_parameters(), held.program.num_parameters() + 1);
  EXPECT_EQ(sampled.SharedEffectBlocks(), std::vector<int>{sampled.thrust_level_block});
  // No effect residual: the level's model keeps the sampler's fused gradient.
  EXPECT_FALSE(candidate.effects.any());
  EXPECT_NE(KinematicFusedGradient::Create(sampled), nullptr);
  EXPECT_EQ(effects::Thrust()->added_shared_parameters(), 1);
  EXPECT_EQ(effects::Thrust()->family(), &kThrustAndMassFamily);
}

}  // namespace
}  // namespace ste::model
