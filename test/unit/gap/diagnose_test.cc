// The diagnosis on simulated flight sets: without an effect the gap is within
// its noise and the verdict is `none`; with flaps extended below 4,000 ft
// (which the base model lacks) the gap is significant, `config` is diagnosed
// and adding it removes most of the gap.
#include "ste/gap/diagnose.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim_util.h"

namespace ste::gap {
namespace {

std::vector<trajectory::FlightSeries> Simulate(double flap_dcd0, uint64_t seed) {
  return test::SimulatedFlights("A320", 4, seed, test::Flaps(flap_dcd0));
}

GapOptions Options() {
  GapOptions o;
  o.candidates = {model::effects::Config(), model::effects::Derate()};
  o.folds = 4;
  return o;
}

// Each clause a candidate earned is in its note: the notes on its form (a
// config candidate's retraction rule) no longer overwrite what came before them
// (the base model's own refit gain), and its prior shifts are named.
void ExpectNotesComplete(const GapReport& r) {
  for (const Candidate& c : r.candidates) {
    if (!c.applicable) continue;
    if (c.base_refit_gain > 0.01 * r.before.per_step) {
      EXPECT_NE(c.note.find("refitted from this fit's point"), std::string::npos) << c.effect << ": " << c.note;
    }
    if (c.effect == "config") {
      EXPECT_NE(c.note.find("flaps retracting"), std::string::npos) << c.note;
    }
    if (!c.prior_shifts.empty()) {
      EXPECT_NE(c.note.find(c.prior_shifts), std::string::npos) << c.note;
    }
  }
}

// One-sided normal quantiles against the table: z(0.025) = 1.9600, z(0.05) = 1.6449.
TEST(Diagnose, ScoreThresholdIsTheOneSidedNormalQuantile) {
  GapOptions o;
  EXPECT_NEAR(ScoreThreshold(o), 1.9600, 1e-4);
  o.held_out_alpha = 0.05;
  EXPECT_NEAR(ScoreThreshold(o), 1.6449, 1e-4);
  o.min_score = 3.5;  // an explicit threshold wins
  EXPECT_DOUBLE_EQ(ScoreThreshold(o), 3.5);
  o.min_score = 0;
  o.held_out_alpha = 0;
  EXPECT_THROW(ScoreThreshold(o), std::invalid_argument);
}

// The in-sample bound: chi-square(k) at 1 - 0.05 / 8 = 0.99375. For k = 1 it
// is z(0.003125)^2 = 2.7344^2 = 7.477; for k = 4, 14.3529 (mpmath: root of
// the regularised gammainc(2, 0, x/2) = 0.99375).
TEST(Diagnose, LikelihoodRatioThresholdIsTheChiSquareBound) {
  const GapOptions o;
  EXPECT_NEAR(LikelihoodRatioThreshold(o, 8, 1), 7.477, 0.005);
  EXPECT_NEAR(LikelihoodRatioThreshold(o, 8, 4), 14.3529, 1e-3);
  EXPECT_EQ(LikelihoodRatioThreshold(o, 8, 0), 0.0);  // a turn term adds no parameter
}

TEST(Diagnose, NoEffectNoGap) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const GapReport r = Diagnose(ac, Simulate(0.0, 21), test::ConstantMassModel(), Options());
  EXPECT_FALSE(r.gap_significant) << "gap " << r.gap_before << " +- " << r.gap_se;
  // Zero in expectation: within 3 standard errors of 0.
  EXPECT_LT(std::fabs(r.gap_before), 3.0 * r.gap_se);
  ASSERT_EQ(r.verdict.size(), 1u);
  EXPECT_EQ(r.verdict[0], "none");
  EXPECT_EQ(r.verdict_basis, VerdictBasis::kNone);
  EXPECT_FALSE(r.reference_polar.applied) << r.reference_polar.note;  // a simulated C_D0 within the published span
  EXPECT_NEAR(r.score_threshold, ScoreThreshold(Options()), 1e-12);
}

// Observed vertical rates a million times the smoothed ones: the base model's MAP cannot fit
// them and is not converged. Its misfit says nothing about unmodelled effects: no reference,
// no candidate, verdict none on the basis "base fit failed".
TEST(Diagnose, ABaseFitThatDidNotConvergeIsNotDiagnosed) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  std::vector<trajectory::FlightSeries> flights = Simulate(0.0, 21);
  for (auto& f : flights)
    for (double& v : f.vs_obs_mps) v *= 1e6;
  const GapReport r = Diagnose(ac, flights, test::ConstantMassModel(), Options());
  EXPECT_FALSE(r.base.converged);
  EXPECT_EQ(r.verdict_basis, VerdictBasis::kBaseFitFailed);
  ASSERT_EQ(r.verdict.size(), 1u);
  EXPECT_EQ(r.verdict[0], "none");
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_TRUE(std::isnan(r.gap_before));
  EXPECT_TRUE(Contains(r.notes, NoteCode::kBaseFitNotConverged));
}

// Thrust 30 % above the model's maximum-climb level (real climbs need about 25 %) on a
// type with a low clean C_D0 (0.016, the low end of most published values): the residuals
// barely change, since C_D0 and the masses absorb it, but the base fit's C_D0 falls below
// every published clean value, and the thrust candidate brings it back.
TEST(Diagnose, ThrustLevelWithoutAMarkIsNamedOnTheReferencePolar) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  sim::Effects e;
  e.thrust_level = 1.3;
  const std::vector<trajectory::FlightSeries> flights = test::SimulatedFlights("A320", 4, 23, e, 0.016);
  GapOptions o = Options();
  o.candidates = {model::effects::Thrust(), model::effects::Derate(), model::effects::Config()};
  const GapReport r = Diagnose(ac, flights, test::ConstantMassModel(), o);
  ASSERT_TRUE(r.reference_polar.applied) << "base C_D0 " << r.base.cd0;
  EXPECT_LT(r.base.cd0, kPublishedCleanCd0Low);
  ASSERT_FALSE(r.verdict.empty());
  EXPECT_EQ(r.verdict[0], "thrust") << r.reference_polar.note;
  EXPECT_EQ(r.verdict_basis, VerdictBasis::kReferencePolar);  // no candidate passed the misfit tests
  EXPECT_GT(r.reference_polar.candidate_cd0_with_reference, r.reference_polar.base_cd0_with_reference);
  EXPECT_GT(r.reference_polar.shrink, 0.5);
  EXPECT_GT(r.after_fit.parameters.at("thrust_level"), 1.1);  // two-sided, towards the simulated 1.3
  ExpectNotesComplete(r);
}

TEST(Diagnose, FlapsBelowTheRetractionAltitudeAreFound) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const GapReport r = Diagnose(ac, Simulate(0.03, 22), test::ConstantMassModel(), Options());
  EXPECT_TRUE(r.gap_significant) << "gap " << r.gap_before << " +- " << r.gap_se;
  ASSERT_FALSE(r.verdict.empty());
  EXPECT_EQ(r.verdict[0], "config");
  EXPECT_GT(r.shrink, 0.7);
  // The fitted increment is near the simulated 0.03.
  const Candidate& c = r.candidates.front();
  EXPECT_EQ(c.effect, "config");
  EXPECT_NEAR(c.fit.parameters.at("flap_dcd0"), 0.03, 0.01);
  ExpectNotesComplete(r);
  // The misfit sits below 4,000 ft: the 3,000-4,000 ft band holds more of the
  // gap than of the steps.
  const WhereEntry* low = nullptr;
  for (const WhereEntry& w : r.where)
    if (w.dimension == "altitude" && w.range == "3000-4000 ft") low = &w;
  ASSERT_NE(low, nullptr);
  EXPECT_GT(low->share, low->step_share);
}

}  // namespace
}  // namespace ste::gap
