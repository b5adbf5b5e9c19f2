// What the output says about e: from the posterior when there is one, from the
// Laplace approximation otherwise; the MAP of e on a prior bound is a warning
// only when no posterior exists (with one, the draws' own bound check decides).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "ste/fit/pipeline.h"
#include "ste/fit/posterior.h"

namespace ste::fit {
namespace {

// A fit whose MAP sits on the upper bound of e with a Laplace sd spanning the prior.
TypeFit MapOnBound() {
  TypeFit fit;
  fit.thrust.engine_matched = true;  // the engine's own calibrated level: no thrust-level caveat
  fit.model.options.UsePaperEPrior();  // flat on [0.85, 0.99]: prior sd 0.14 / sqrt(12)
  fit.model.options.cd0_prior_sd = 0.005;
  fit.map.e = 0.99;
  fit.map.e_on_prior_bound = true;
  fit.map.laplace.ok = true;
  fit.map.laplace.cd0_sd = 0.004;
  fit.map.laplace.e_sd = 0.25;
  fit.map.warnings = {{FindingCode::kSolverNotConverged, "the solver stopped before convergence: x"},
                      {FindingCode::kEOnPriorBound, "e sits on a bound of its prior (0.990000)"}};
  return fit;
}

Posterior PosteriorWith(double e_mean, double e_sd, double cd0_sd) {
  Posterior p;
  p.draws_per_chain = 1000;
  p.e.mean = e_mean;
  p.e.sd = e_sd;
  p.cd0.sd = cd0_sd;
  return p;
}

// The contraction of e is measured against the sd of its prior: for the default
// truncated Normal that sd comes from the closed form, checked here by a
// midpoint-rule integration of the truncated density.
TEST(Identifiability, TruncatedNormalPriorSdOfE) {
  model::ModelOptions o;
  ASSERT_FALSE(o.e_prior_flat());
  for (const auto& [lo, hi] : {std::pair{0.6, 1.0}, std::pair{0.78, 0.95}, std::pair{0.5, 0.81}}) {
    o.e_min = lo, o.e_max = hi;
    const int n = 200000;
    double z = 0, m1 = 0, m2 = 0;
    for (int i = 0; i < n; ++i) {
      const double e = lo + (i + 0.5) * (hi - lo) / n;
      const double w = std::exp(-0.5 * std::pow((e - o.e_prior_mean) / o.e_prior_sd, 2));
      z += w, m1 += w * e, m2 += w * e * e;
    }
    const double mean = m1 / z;
    EXPECT_NEAR(o.EPriorSd(), std::sqrt(m2 / z - mean * mean), 1e-7) << lo << " " << hi;
  }
  o.UsePaperEPrior();
  EXPECT_DOUBLE_EQ(o.EPriorSd(), 0.14 / std::sqrt(12.0));
}

TEST(Identifiability, LaplaceWithoutPosterior) {
  const TypeFit fit = MapOnBound();
  const Identifiability id = AssessIdentifiability(fit, nullptr);
  EXPECT_EQ(id.source, "laplace");
  EXPECT_NEAR(id.cd0_contraction, 1 - std::pow(0.004 / 0.005, 2), 1e-12);
  EXPECT_LT(id.e_contraction, 0.0);  // sd 0.25 against the prior's 0.14 / sqrt(12) = 0.0404
  EXPECT_NE(id.verdict.find("prior bound"), std::string::npos);
  EXPECT_EQ(MapWarnings(fit, nullptr).size(), 2u);
  EXPECT_TRUE(MapNotes(fit, nullptr).empty());
}

TEST(Identifiability, PosteriorDecidesWhenPresent) {
  const TypeFit fit = MapOnBound();
  const double prior_sd = 0.14 / std::sqrt(12.0);
  // Posterior sd at 90 % of the prior's: contraction 0.19, prior-dominated.
  const Posterior weak = PosteriorWith(0.924, 0.9 * prior_sd, 0.001);
  const Identifiability id = AssessIdentifiability(fit, &weak);
  EXPECT_EQ(id.source, "posterior");
  EXPECT_NEAR(id.e_contraction, 1 - 0.81, 1e-12);
  EXPECT_NEAR(id.cd0_contraction, 1 - std::pow(0.001 / 0.005, 2), 1e-12);
  EXPECT_NE(id.verdict.find("weakly identified"), std::string::npos);
  EXPECT_EQ(id.verdict.find("prior bound"), std::string::npos);
  // The bound warning becomes a note naming both values; the other warning stays.
  const auto w = MapWarnings(fit, &weak);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].code, FindingCode::kSolverNotConverged);
  const auto n = MapNotes(fit, &weak);
  ASSERT_EQ(n.size(), 1u);
  EXPECT_NE(n[0].find("0.990"), std::string::npos);
  EXPECT_NE(n[0].find("0.924"), std::string::npos);
  // A posterior sd at 30 % of the prior's: contraction 0.91, constrained.
  const Posterior strong = PosteriorWith(0.9, 0.3 * prior_sd, 0.001);
  const std::string kinematic = AssessIdentifiability(fit, &strong).verdict;
  EXPECT_NE(kinematic.find("constrained"), std::string::npos);
  // In the kinematic model what constrains e is the normaliser, not verified there.
  EXPECT_NE(kinematic.find("unverified"), std::string::npos);
  TypeFit without = fit;
  without.model.options.state_prior_normaliser = false;
  const std::string plain = AssessIdentifiability(without, &strong).verdict;
  EXPECT_NE(plain.find("constrained"), std::string::npos);
  EXPECT_EQ(plain.find("unverified"), std::string::npos);
}

// Draws of e piled against a bound have a small sd, so a contraction
// well above 0.5; the warning then says the data do not identify e, and the
// verdict must say the same, not "constrained".
TEST(Identifiability, DrawsPiledAtABoundAreNotConstrained) {
  TypeFit fit = MapOnBound();
  Posterior piled = PosteriorWith(0.985, 0.004, 0.001);
  piled.warnings.push_back({FindingCode::kEPiledAtBound, "e piles against a bound of its prior"});
  const Identifiability id = AssessIdentifiability(fit, &piled);
  EXPECT_GT(id.e_contraction, 0.5);
  EXPECT_EQ(id.verdict.find("constrained"), std::string::npos) << id.verdict;
  EXPECT_NE(id.verdict.find("not identified"), std::string::npos) << id.verdict;
  const auto caveats = PolarCaveats(fit, &piled);
  EXPECT_NE(std::find(caveats.begin(), caveats.end(), "e on a prior bound"), caveats.end());
  EXPECT_EQ(std::find(caveats.begin(), caveats.end(), "e prior-dominated"), caveats.end());
}

TEST(PolarCaveats, NamesEachReason) {
  TypeFit fit = MapOnBound();
  fit.flight_indices = {0, 1, 2};
  fit.map.converged = false;
  fit.map.cd0 = 0.002;  // 5 % quantile 0.002 - 1.645 * 0.004 < 0.001
  auto has = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  const auto map_only = PolarCaveats(fit, nullptr);
  EXPECT_TRUE(has(map_only, "MAP not converged"));
  EXPECT_TRUE(has(map_only, "C_D0 piled at 0"));
  EXPECT_TRUE(has(map_only, "e on a prior bound"));
  EXPECT_TRUE(has(map_only, "e prior-dominated"));
  EXPECT_FALSE(has(map_only, "few flights"));  // three flights
  EXPECT_FALSE(has(map_only, "R-hat above 1.01"));

  const double prior_sd = 0.14 / std::sqrt(12.0);
  Posterior good = PosteriorWith(0.92, 0.3 * prior_sd, 0.001);
  good.cd0.rhat = good.k.rhat = good.e.rhat = 1.001;
  fit.map.converged = true;
  fit.flight_indices = {0};
  const auto sampled = PolarCaveats(fit, &good);
  EXPECT_FALSE(has(sampled, "MAP not converged"));
  EXPECT_FALSE(has(sampled, "C_D0 piled at 0"));  // the draws decide, and they are not piled
  EXPECT_FALSE(has(sampled, "e on a prior bound"));
  EXPECT_TRUE(has(sampled, "few flights"));
  EXPECT_FALSE(has(sampled, "R-hat above 1.01"));
  good.k.rhat = 1.05;
  EXPECT_TRUE(has(PolarCaveats(fit, &good), "R-hat above 1.01"));
  good.k.rhat = NAN;
  EXPECT_TRUE(has(PolarCaveats(fit, &good), "R-hat not available"));
  EXPECT_FALSE(has(PolarCaveats(fit, &good), "R-hat above 1.01"));

  fit.flight_indices = {0, 1, 2};
  good.k.rhat = 1.001;
  EXPECT_TRUE(PolarCaveats(fit, &good).empty());
}

TEST(Identifiability, TooFewDrawsFallBackToLaplace) {
  const TypeFit fit = MapOnBound();
  Posterior p = PosteriorWith(0.92, 0.01, 0.001);
  p.draws_per_chain = 2;  // an interrupted run with no usable summary
  EXPECT_EQ(AssessIdentifiability(fit, &p).source, "laplace");
  EXPECT_EQ(MapWarnings(fit, &p).size(), 2u);
}

}  // namespace
}  // namespace ste::fit
