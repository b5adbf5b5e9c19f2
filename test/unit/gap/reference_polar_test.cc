// The reference-polar check on hand-made fits: it applies only to a C_D0 outside the
// published clean span, names the candidate that saves the most cost under the published
// prior on C_D0 among those that reach their bound, and names none when none does.
#include "ste/gap/reference_polar.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ste::gap {
namespace {

FitSummary Fit(double cd0, double cost = 100.0) {
  FitSummary f;
  f.cd0 = cd0;
  f.cost = cost;
  f.converged = true;
  return f;
}

// A candidate whose own fit has C_D0 cd0 and whose refit with the published prior has
// C_D0 cd0_ref at cost cost_ref.
ReferenceCandidate Make(const std::string& effect, double cd0, double cd0_ref, double cost_ref, double min_gain = 0.0) {
  Effect e;
  EXPECT_TRUE(FromString(effect, &e)) << effect;
  return {e, Fit(cd0), Fit(cd0_ref, cost_ref), min_gain};
}

TEST(ReferencePolar, NotAppliedInsideThePublishedSpan) {
  for (double cd0 : {kPublishedCleanCd0Low, 0.02, kPublishedCleanCd0High}) {
    const ReferencePolarCheck r = CheckReferencePolar(Fit(cd0), Fit(cd0), {Make("thrust", 0.024, 0.024, 90.0)});
    EXPECT_FALSE(r.applied) << cd0;
    EXPECT_TRUE(r.candidate.empty());
    EXPECT_EQ(r.shrink, 0.0);
  }
  EXPECT_FALSE(OutsidePublishedCleanSpan(0.02));
  EXPECT_TRUE(OutsidePublishedCleanSpan(0.0119));
  EXPECT_TRUE(OutsidePublishedCleanSpan(0.034));
}

TEST(ReferencePolar, NamesTheLargestPosteriorGainUnderThePublishedPrior) {
  ReferenceCandidate failed = Make("derate", 0.02, 0.024, 80.0);  // would save the most, but did not converge
  failed.fit_with_reference.converged = false;
  const std::vector<ReferenceCandidate> cands = {
      failed,
      Make("config", 0.009, 0.013, 99.0),  // saves 1
      Make("thrust", 0.010, 0.021, 96.5),  // saves 3.5; its own fit stays low (the prior holds f)
      Make("wind", 0.008, 0.012, 101.0)};  // costs more
  const ReferencePolarCheck r = CheckReferencePolar(Fit(0.008), Fit(0.011, 100.0), cands);
  ASSERT_TRUE(r.applied);
  EXPECT_EQ(r.candidate, "thrust");
  EXPECT_DOUBLE_EQ(r.candidate_cd0, 0.010);
  EXPECT_DOUBLE_EQ(r.candidate_cd0_with_reference, 0.021);
  EXPECT_DOUBLE_EQ(r.base_cd0_with_reference, 0.011);
  EXPECT_DOUBLE_EQ(r.posterior_gain, 3.5);
  ASSERT_EQ(r.posterior_gains.size(), 3u);  // the failed refit has none
  EXPECT_EQ(r.posterior_gains[2].first, "wind");
  EXPECT_DOUBLE_EQ(r.posterior_gains[2].second, -1.0);
  // Distance to the median on the log scale, both with the published prior:
  // |log(0.011 / m)| = 0.784, |log(0.021 / m)| = 0.138.
  const double m = kPublishedCleanCd0Median;
  EXPECT_NEAR(r.shrink, 1.0 - std::log(m / 0.021) / std::log(m / 0.011), 1e-12);
  EXPECT_NEAR(r.shrink, 0.824, 0.001);
}

// Each candidate must save at least half the likelihood-ratio bound of its parameters:
// a large saving from many parameters can lose to a smaller one from one.
TEST(ReferencePolar, EachSavingMustReachItsBound) {
  const std::vector<ReferenceCandidate> cands = {Make("wind", 0.008, 0.020, 94.0, 7.5),     // saves 6 < 7.5
                                                 Make("thrust", 0.010, 0.019, 95.0, 3.74)};  // saves 5 >= 3.74
  const ReferencePolarCheck r = CheckReferencePolar(Fit(0.008), Fit(0.011, 100.0), cands);
  EXPECT_EQ(r.candidate, "thrust");
  const ReferencePolarCheck none =
      CheckReferencePolar(Fit(0.008), Fit(0.011, 100.0), {Make("derate", 0.008, 0.0112, 99.86, 3.74)});
  EXPECT_TRUE(none.candidate.empty());  // 0.14 saved: not worth naming
  ASSERT_EQ(none.posterior_gains.size(), 1u);
  EXPECT_NEAR(none.posterior_gains[0].second, 0.14, 1e-9);
}

// A candidate that saves the most but leaves C_D0 outside the published span
// under the published prior does not explain the polar (seen on a real A333 set:
// 0.0429 -> 0.0433 named); the next one that brings it inside is named.
TEST(ReferencePolar, ACandidateThatLeavesThePolarOutsideIsNotNamed) {
  const std::vector<ReferenceCandidate> cands = {Make("config", 0.043, 0.0433, 95.0),   // saves 5, stays above
                                                 Make("thrust", 0.040, 0.030, 97.0)};  // saves 3, inside
  const ReferencePolarCheck r = CheckReferencePolar(Fit(0.043), Fit(0.0429, 100.0), cands);
  ASSERT_TRUE(r.applied);
  EXPECT_EQ(r.candidate, "thrust");
  ASSERT_EQ(r.posterior_gains.size(), 2u);  // both savings are still reported
  EXPECT_DOUBLE_EQ(r.posterior_gains[0].second, 5.0);
  const ReferencePolarCheck none = CheckReferencePolar(Fit(0.043), Fit(0.0429, 100.0), {cands[0]});
  EXPECT_TRUE(none.candidate.empty());
  EXPECT_NE(none.note.find("inside that span"), std::string::npos) << none.note;
}

// Two members of the thrust-and-mass family that save about as much (0.85 apart, below
// the 1-parameter bound 3.74): the one with fewer parameters (thrust, 1; derate, one per
// flight) is named and the family reported (seen on a real A333 set: thrust 25.67,
// derate 24.82). With a clear margin the larger saving is named, separated.
TEST(ReferencePolar, TwoMembersOfAFamilyThatSaveAlikeAreReportedAsTheFamily) {
  ReferenceCandidate derate = Make("derate", 0.043, 0.031, 74.33, 3.74 * 2);
  derate.added_parameters = 2;
  ReferenceCandidate thrust = Make("thrust", 0.043, 0.031, 75.18, 3.74);
  const ReferencePolarCheck r = CheckReferencePolar(Fit(0.043), Fit(0.0429, 100.0), {derate, thrust});
  EXPECT_EQ(r.candidate, "thrust");
  EXPECT_EQ(r.runner_up, "derate");
  EXPECT_FALSE(r.separated);
  EXPECT_EQ(r.family, "thrust and mass");
  EXPECT_FALSE(r.separated_by.empty());
  EXPECT_NEAR(r.posterior_gain, 24.82, 1e-9);  // the named candidate's own saving
  EXPECT_NE(r.note.find("family"), std::string::npos) << r.note;

  ReferenceCandidate clear = Make("derate", 0.043, 0.031, 60.0, 3.74 * 2);
  clear.added_parameters = 2;
  const ReferencePolarCheck s = CheckReferencePolar(Fit(0.043), Fit(0.0429, 100.0), {clear, thrust});
  EXPECT_EQ(s.candidate, "derate");  // 40 against 24.82: more than the bound apart
  EXPECT_EQ(s.runner_up, "thrust");
  EXPECT_TRUE(s.separated);
  EXPECT_TRUE(s.family.empty());

  // Different families, not separated: the simpler one is named, the other not excluded.
  ReferenceCandidate config = Make("config", 0.043, 0.031, 74.5, 3.74);
  const ReferencePolarCheck t = CheckReferencePolar(Fit(0.043), Fit(0.0429, 100.0), {derate, config});
  EXPECT_EQ(t.candidate, "config");
  EXPECT_FALSE(t.separated);
  EXPECT_TRUE(t.family.empty());
  EXPECT_NE(t.note.find("not excluded"), std::string::npos) << t.note;
}

TEST(ReferencePolar, NamesNoneWhenNothingSavesCost) {
  const ReferencePolarCheck r =
      CheckReferencePolar(Fit(0.045), Fit(0.03, 100.0), {Make("thrust", 0.044, 0.03, 100.5)});
  EXPECT_TRUE(r.applied);
  EXPECT_TRUE(r.candidate.empty());
  EXPECT_NE(r.note.find("above the published clean span"), std::string::npos) << r.note;
  FitSummary base_failed = Fit(0.03);
  base_failed.converged = false;
  EXPECT_TRUE(CheckReferencePolar(Fit(0.045), base_failed, {Make("thrust", 0.04, 0.022, 50.0)}).candidate.empty());
}

FitSummary FitWithMass(double cd0, double cost, double mean_mass_kg) {
  FitSummary f = Fit(cd0, cost);
  f.mean_mass_kg = mean_mass_kg;
  return f;
}

// No candidate qualifies, but the base model reaches the span under the
// published prior by taking the masses down: the check says the polar is not
// identified against the mass and names the thrust-and-mass family.
TEST(ReferencePolar, MassesThatAbsorbTheLowPolarAreNamedAsTheThrustMassTrade) {
  const std::vector<ReferenceCandidate> none_saves = {Make("thrust", 0.010, 0.018, 101.0, 1.92)};
  const ReferencePolarCheck r =
      CheckReferencePolar(FitWithMass(0.010, 100.0, 60000), FitWithMass(0.018, 101.5, 55000), none_saves);
  ASSERT_TRUE(r.applied);
  EXPECT_TRUE(r.candidate.empty());
  EXPECT_NEAR(r.mass_shift, 55000.0 / 60000.0 - 1, 1e-12);
  EXPECT_EQ(r.family, model::kThrustAndMassFamily.name);
  EXPECT_EQ(r.separated_by, model::kThrustAndMassFamily.separated_by);
  EXPECT_NE(r.note.find("moving the masses down 8.3 % (cost +1.50)"), std::string::npos) << r.note;

  // Not said when the masses stay (under 1 %), when they move the other way, when
  // the base stays outside the span under the prior, or when no mass was fitted.
  for (const auto& [with_ref, label] :
       {std::pair{FitWithMass(0.018, 101.5, 59700), "masses stay"},
        std::pair{FitWithMass(0.018, 101.5, 65000), "masses up as C_D0 goes up"},
        std::pair{FitWithMass(0.011, 101.5, 55000), "still below the span"},
        std::pair{Fit(0.018, 101.5), "no mass"}}) {
    const ReferencePolarCheck q = CheckReferencePolar(FitWithMass(0.010, 100.0, 60000), with_ref, none_saves);
    EXPECT_TRUE(std::isnan(q.mass_shift)) << label;
    EXPECT_TRUE(q.family.empty()) << label;
  }
  // A candidate that qualifies is named as before, without the mass note.
  const ReferencePolarCheck named = CheckReferencePolar(
      FitWithMass(0.010, 100.0, 60000), FitWithMass(0.018, 101.5, 55000), {Make("thrust", 0.010, 0.022, 98.0, 1.92)});
  EXPECT_EQ(named.candidate, "thrust");
  EXPECT_TRUE(std::isnan(named.mass_shift));
}

// The published prior: the mean and sd of the 20 types of Table VIII
// (data/reference/paper_table_viii.csv, column cd0_clean), replacing only the C_D0 prior.
TEST(ReferencePolar, PublishedPriorReplacesOnlyTheCd0Prior) {
  model::ModelOptions o;
  o.e_prior_mean = 0.83;
  const model::ModelOptions p = WithPublishedCd0Prior(o);
  EXPECT_DOUBLE_EQ(p.cd0_prior_mean, kPublishedCleanCd0Mean);
  EXPECT_DOUBLE_EQ(p.cd0_prior_sd, kPublishedCleanCd0Sd);
  EXPECT_DOUBLE_EQ(p.e_prior_mean, 0.83);
  EXPECT_LT(kPublishedCleanCd0Low, kPublishedCleanCd0Median);
  EXPECT_LT(kPublishedCleanCd0Median, kPublishedCleanCd0High);
}

}  // namespace
}  // namespace ste::gap
