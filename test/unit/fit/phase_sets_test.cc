// FitPhaseSets on the recorder's whole flight with both thrust levels sampled
// under a wide prior: each level's contraction is reported only for the sets
// it enters; with the recorded mass the climb and descent together fix the
// climb's level, at the value the shipped calibration took from the fuel flow
// by another route, while the climb alone trades it against C_D0 and, without
// the mass, against the mass.
#include <gtest/gtest.h>

#include <cmath>

#include "ste/aircraft/thrust_calibration.h"
#include "ste/fit/phase_sets.h"
#include "ste/fit/pipeline.h"
#include "test_util.h"

namespace ste::fit {
namespace {

using trajectory::FlightPhase;

std::vector<PhaseSetFit> RecorderSets(bool use_mass) {
  FitRequest req;
  req.inputs = {test::SourcePath("data/recorder/A320_qar2023_full.csv.gz")};
  req.phases = {FlightPhase::kClimb, FlightPhase::kDescent};
  req.fuel_flow = FitRequest::FuelFlowConvention::kPerEngine;
  req.thrust_source = FitRequest::ThrustSource::kPrior;
  req.thrust_factor_prior.mean = 1.0;  // wide, and away from the calibration
  req.thrust_factor_prior.log_sd = 0.3;
  req.model.use_recorded_mass = use_mass;
  const LoadResult loaded = LoadFlights(req);
  const std::vector<TypeGroup> groups = GroupByType(loaded);
  EXPECT_EQ(groups.size(), 1u);
  return FitType(loaded, groups.at(0), req).phase_sets;
}

TEST(PhaseSets, EachLevelsContractionIsReportedWhereItEnters) {
  const std::vector<PhaseSetFit> sets = RecorderSets(true);
  ASSERT_EQ(sets.size(), 3u);  // climb, descent, joint
  const PhaseSetFit &climb = sets[0], &descent = sets[1], &joint = sets[2];
  ASSERT_EQ(climb.phases, std::vector<FlightPhase>{FlightPhase::kClimb});
  ASSERT_EQ(descent.phases, std::vector<FlightPhase>{FlightPhase::kDescent});
  // The climb's level does not enter a descent, nor the idle level a climb.
  EXPECT_TRUE(std::isnan(descent.thrust_factor_contraction));
  EXPECT_TRUE(std::isnan(climb.idle_thrust_level_contraction));
  ASSERT_TRUE(std::isfinite(climb.thrust_factor_contraction) && std::isfinite(joint.thrust_factor_contraction));
  EXPECT_NEAR(climb.thrust_factor_contraction,
              1.0 - std::pow(climb.thrust_factor_sd / climb.thrust_factor / 0.3, 2), 1e-12);
  ASSERT_TRUE(std::isfinite(descent.idle_thrust_level_contraction));
  ASSERT_TRUE(std::isfinite(joint.idle_thrust_level_contraction));
  // The descent fixes C_D0, which the climb alone trades against its level:
  // together the level is better determined than from the climb.
  EXPECT_GT(joint.thrust_factor_contraction, climb.thrust_factor_contraction);
  EXPECT_LT(joint.thrust_factor_sd, 0.5 * climb.thrust_factor_sd);
  // ... and agrees with the engine's calibration, taken from the recorder's
  // fuel flow through a cruise-calibrated TSFC (data/thrust_calibration.csv).
  const aircraft::ThrustCalibration* cal = aircraft::ThrustCalibrationTable::Builtin().Find("CFM56-5B4");
  ASSERT_NE(cal, nullptr);
  const double cal_sd = cal->factor * cal->log_sd;
  EXPECT_LT(std::fabs(joint.thrust_factor - cal->factor), 2.0 * std::hypot(joint.thrust_factor_sd, cal_sd))
      << joint.thrust_factor << " +- " << joint.thrust_factor_sd << " vs " << cal->factor << " +- " << cal_sd;
}

TEST(PhaseSets, WithoutItsMassTheClimbDoesNotFixItsLevel) {
  const std::vector<PhaseSetFit> known = RecorderSets(true), unknown = RecorderSets(false);
  ASSERT_EQ(unknown.size(), 3u);
  ASSERT_TRUE(std::isfinite(unknown[0].thrust_factor_contraction));
  // The level trades against the free mass: a further parameter correlated
  // with it can only widen its Laplace sd (here it about doubles).
  const auto log_sd = [](const PhaseSetFit& x) { return x.thrust_factor_sd / x.thrust_factor; };
  EXPECT_GT(log_sd(unknown[0]), 1.2 * log_sd(known[0])) << log_sd(unknown[0]) << " vs " << log_sd(known[0]);
  EXPECT_LT(unknown[0].thrust_factor_contraction, known[0].thrust_factor_contraction);
}

}  // namespace
}  // namespace ste::fit
