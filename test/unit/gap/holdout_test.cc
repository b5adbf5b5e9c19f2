// The held-out check on simulated flight sets: with flaps extended below
// 4,000 ft in every flight (which the base model lacks) the training
// diagnoses select `config` and, carried to the withheld flights with the
// training parameters fixed, it removes most of their gap; without an effect
// nothing is selected and the withheld shrink is zero; one flight is refused.
#include "ste/gap/holdout.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim_util.h"

namespace ste::gap {
namespace {

std::vector<trajectory::FlightSeries> Simulate(double flap_dcd0, uint64_t seed, int n) {
  return test::SimulatedFlights("A320", n, seed, test::Flaps(flap_dcd0));
}

HoldoutOptions Options() {
  HoldoutOptions o;
  o.folds = 3;  // 6 flights: training sets of 4 (cross-validated over 4 folds), 2 withheld
  o.gap.candidates = {model::effects::Config(), model::effects::Derate()};
  o.gap.folds = 4;
  return o;
}

TEST(Holdout, FlapsSelectedOnTrainingShrinkTheWithheldGap) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  // dC_D0 0.05 below 4,000 ft (a take-off flap increment, near the largest an A320 still climbs with):
  // large enough that 4 training flights select it in every fold. At 0.04 they did so in 1 of 3 folds
  // (measured with the base model's normalised trajectory prior), at 0.03 the selection is a coin
  // flip: the diagnosis' sensitivity with few flights (README, --validate), not the held-out logic tested.
  const HoldoutResult h = Holdout(ac, Simulate(0.05, 22, 6), test::ConstantMassModel(), Options());
  ASSERT_EQ(h.folds.size(), 3u);
  ASSERT_EQ(h.withheld.size(), 6u);
  int config = 0;
  for (const HoldoutFold& f : h.folds) {
    EXPECT_EQ(f.train.size(), 4u);
    EXPECT_EQ(f.test.size(), 2u);
    EXPECT_TRUE(f.cross_validated);
    config += f.verdict.front() == "config";
  }
  EXPECT_EQ(config, 3) << "config selected on " << config << " of 3 training sets";
  // The withheld flights carry a gap, and the selected effect removes most of it,
  // clearly more than its jackknife se.
  EXPECT_GT(h.gap_before, 0.0);
  EXPECT_GT(h.shrink, 0.5) << "shrink " << h.shrink << " +- " << h.shrink_se;
  EXPECT_GT(h.shrink, 2.0 * h.shrink_se);
  EXPECT_GT(h.gain, 2.0 * h.gain_se);
  for (const HoldoutFlight& w : h.withheld) EXPECT_LT(w.misfit_after, w.misfit_before) << w.file;
}

TEST(Holdout, NoEffectNothingSelectedZeroShrink) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const HoldoutResult h = Holdout(ac, Simulate(0.0, 21, 6), test::ConstantMassModel(), Options());
  for (const HoldoutFold& f : h.folds) {
    ASSERT_EQ(f.verdict.size(), 1u);
    EXPECT_EQ(f.verdict[0], "none");
  }
  // Nothing carried over: the withheld fit is the base fit, gain and shrink are 0.
  EXPECT_DOUBLE_EQ(h.gain, 0.0);
  EXPECT_DOUBLE_EQ(h.shrink, 0.0);
  // The withheld gap itself is zero within its noise: the base model describes the data.
  double mean = 0, ss = 0;
  for (const HoldoutFlight& w : h.withheld) mean += w.gap_before / h.withheld.size();
  for (const HoldoutFlight& w : h.withheld) ss += (w.gap_before - mean) * (w.gap_before - mean);
  const double se = std::sqrt(ss / (h.withheld.size() - 1) / h.withheld.size());
  EXPECT_LT(std::fabs(mean), 3.0 * se + 0.05 * h.folds.front().reference);
}

TEST(Holdout, OneFlightIsRefused) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  EXPECT_THROW(Holdout(ac, Simulate(0.0, 23, 1), test::ConstantMassModel(), Options()), std::invalid_argument);
}

}  // namespace
}  // namespace ste::gap
