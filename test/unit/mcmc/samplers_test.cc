// NUTS and Metropolis on targets with known moments. Tolerances are 4 Monte Carlo
// standard errors (MCSE from the ESS of the chains themselves), seeds are fixed.
#include <chrono>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "mcmc_test_targets.h"
#include "ste/diagnostics/diagnostics.h"
#include "ste/mcmc/nuts.h"
#include "ste/mcmc/run.h"

namespace ste::mcmc {
namespace {

using diagnostics::EssBulk;
using diagnostics::McseMean;
using diagnostics::RankRhat;
using testing::Derived;
using testing::ZScore;

constexpr double kZ = 4.0;

SamplerOptions Options(int warmup, int draws, uint64_t seed) {
  SamplerOptions o;
  o.chains = 4;
  o.warmup = warmup;
  o.draws = draws;
  o.seed = seed;
  o.threads = 2;
  o.integrator = SamplerOptions::kLeapfrog;
  return o;
}

double MeanStat(const SampleResult& r, const std::string& name) {
  return r.StatDraws(name).mean();
}

TEST(Nuts, StandardNormal100D) {
  const int dim = 100;
  testing::DiagNormal target(Eigen::VectorXd::Ones(dim));
  const auto start = std::chrono::steady_clock::now();
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(dim), Options(500, 1000, 11), nullptr, nullptr);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const ChainResult& c : r.chains) ASSERT_TRUE(c.error.empty()) << c.error;
  int worst_mean = 0, worst_var = 0;
  double min_ess = INFINITY, max_z_mean = 0, max_z_var = 0;
  for (int i = 0; i < dim; ++i) {
    const Eigen::MatrixXd x = r.ParameterDraws(i);
    const Eigen::MatrixXd x2 = x.array().square().matrix();
    const double z_mean = ZScore(x, 0.0), z_var = ZScore(x2, 1.0);
    if (z_mean > max_z_mean) { max_z_mean = z_mean; worst_mean = i; }
    if (z_var > max_z_var) { max_z_var = z_var; worst_var = i; }
    min_ess = std::min(min_ess, EssBulk(x));
    EXPECT_LT(RankRhat(x), 1.01) << i;
  }
  EXPECT_LT(max_z_mean, kZ) << "mean of theta." << worst_mean + 1;
  EXPECT_LT(max_z_var, kZ) << "variance of theta." << worst_var + 1;
  EXPECT_GT(min_ess, 1000.0);
  EXPECT_EQ(r.TotalDivergent(), 0);
  const double leapfrogs = MeanStat(r, "n_leapfrog__");
  const double accept = MeanStat(r, "accept_stat__");
  EXPECT_NEAR(accept, 0.8, 0.1);
  double sampling_s = 0;
  int64_t grads = 0;
  for (const ChainResult& c : r.chains) { sampling_s += c.sampling_seconds; grads += c.num_evaluations; }
  std::cout << "[100-D normal] min bulk ESS " << min_ess << ", ESS/s (min ESS / chain-summed sampling s) "
            << min_ess / sampling_s << ", leapfrogs/draw " << leapfrogs << ", accept " << accept
            << ", step size " << r.chains[0].adaptation.step_size << ", gradient evals " << grads
            << ", wall " << seconds << " s\n";
  RecordProperty("min_ess_bulk", std::to_string(min_ess));
  RecordProperty("leapfrogs_per_draw", std::to_string(leapfrogs));
}

// The diagonal metric must not allocate anything of size dim^2 (fleet-scale
// models have 10^5-10^6 parameters): a 100,000-dimensional normal would need
// 80 GB per dense matrix. The run is short; the moments are not the point.
TEST(Nuts, DiagonalMetricScalesToVeryHighDimension) {
  const int dim = 100000;
  testing::DiagNormal target(Eigen::VectorXd::Ones(dim));
  SamplerOptions o = Options(20, 5, 3);
  o.chains = 2;
  o.max_depth = 3;  // short trees: this checks memory, not mixing
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(dim), o, nullptr, nullptr);
  for (const ChainResult& c : r.chains) ASSERT_TRUE(c.error.empty()) << c.error;
  EXPECT_EQ(r.chains[0].draws.rows(), 5);
  EXPECT_EQ(r.chains[0].draws.cols(), dim);
}

class CorrelatedGaussian : public ::testing::TestWithParam<SamplerOptions::Metric> {};

TEST_P(CorrelatedGaussian, MomentsWithinMcse) {
  const double rho = 0.99;
  Eigen::MatrixXd cov(2, 2);
  cov << 1.0, rho, rho, 1.0;
  Eigen::VectorXd mu(2);
  mu << 1.0, -2.0;
  testing::Gaussian target(mu, cov);
  SamplerOptions o = Options(1000, 1000, 21);
  o.metric = GetParam();
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(2), o, nullptr, nullptr);
  for (const ChainResult& c : r.chains) ASSERT_TRUE(c.error.empty()) << c.error;
  for (int i = 0; i < 2; ++i) {
    const Eigen::MatrixXd x = r.ParameterDraws(i);
    EXPECT_LT(ZScore(x, mu[i]), kZ) << "mean " << i;
    const Eigen::MatrixXd dev2 = (x.array() - mu[i]).square().matrix();
    EXPECT_LT(ZScore(dev2, 1.0), kZ) << "variance " << i;
    EXPECT_LT(RankRhat(x), 1.01);
  }
  const Eigen::MatrixXd cross = Derived(r, [&](const Eigen::RowVectorXd& t) { return (t[0] - mu[0]) * (t[1] - mu[1]); });
  EXPECT_LT(ZScore(cross, rho), kZ) << "covariance";
  const double leapfrogs = MeanStat(r, "n_leapfrog__");
  std::cout << "[rho 0.99, " << ToString(o.metric) << "] leapfrogs/draw " << leapfrogs << ", bulk ESS x1 "
            << EssBulk(r.ParameterDraws(0)) << ", step " << r.chains[0].adaptation.step_size << "\n";
  if (o.metric == SamplerOptions::kDense) {
    // The dense metric learns the correlation: few leapfrogs, covariance close to cov.
    EXPECT_LT(leapfrogs, 10.0);
    const Eigen::MatrixXd& m = r.chains[0].adaptation.inv_metric_dense;
    ASSERT_EQ(m.rows(), 2);
    EXPECT_NEAR(m(0, 1) / std::sqrt(m(0, 0) * m(1, 1)), rho, 0.01);
  } else {
    EXPECT_GT(leapfrogs, 10.0);  // diagonal metric cannot undo the correlation
    EXPECT_EQ(r.chains[0].adaptation.inv_metric_diag.size(), 2);
  }
}

INSTANTIATE_TEST_SUITE_P(Metrics, CorrelatedGaussian,
                         ::testing::Values(SamplerOptions::kDiag, SamplerOptions::kDense),
                         [](const ::testing::TestParamInfo<SamplerOptions::Metric>& p) {
                           return std::string(p.param == SamplerOptions::kDiag ? "Diag" : "Dense");
                         });

TEST(Nuts, FunnelCountsDivergences) {
  testing::Funnel target(10);
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(10), Options(500, 1000, 31), nullptr, nullptr);
  int divergent = 0;
  for (const ChainResult& c : r.chains) {
    ASSERT_TRUE(c.error.empty()) << c.error;
    EXPECT_EQ(c.draws.rows(), 1000);
    EXPECT_TRUE(c.draws.allFinite());
    EXPECT_TRUE(c.stats.allFinite());
    EXPECT_TRUE(std::isfinite(c.adaptation.step_size));
    divergent += c.num_divergent;
    // The counter agrees with the divergent__ column.
    const int col = r.StatIndex("divergent__");
    EXPECT_EQ(c.num_divergent, static_cast<int>(c.stats.col(col).sum()));
  }
  std::cout << "[funnel 10-D] divergent transitions (4 x 1000 draws): " << divergent << "\n";
  EXPECT_GT(divergent, 0);
  EXPECT_EQ(divergent, r.TotalDivergent());
}

// x1 ~ N(0, 1), x2 | x1 ~ N(b x1^2, s^2): E x2 = b, Var x2 = s^2 + 2 b^2.
void ExpectBananaMoments(const SampleResult& r, double b, double s) {
  for (const ChainResult& c : r.chains) ASSERT_TRUE(c.error.empty()) << c.error;
  const Eigen::MatrixXd x1 = r.ParameterDraws(0), x2 = r.ParameterDraws(1);
  EXPECT_LT(ZScore(x1, 0.0), kZ);
  EXPECT_LT(ZScore(x2, b), kZ);
  EXPECT_LT(ZScore(x1.array().square().matrix(), 1.0), kZ);
  EXPECT_LT(ZScore((x2.array() - b).square().matrix(), s * s + 2 * b * b), kZ);
  EXPECT_LT(RankRhat(x2), 1.01);
}

// A banana NUTS samples right from any seed. The curvature across the banana
// grows as 4 b^2 x1^2 / s^2 away from its centre; at b = 0.5, s = 1 only the
// far tails exceed what one adapted step size integrates stably, and the rare
// divergences there leave the moments within MCSE from every seed tried. At
// s = 0.5 (four times the curvature) much more of the tails exceeds that step:
// every run diverges there and, from some seeds, the tails are under-sampled
// (the variance of x2 off by several MCSE), a limit of a single step size that
// Stan's NUTS shares and that the divergence counter reports (docs/sampler.md).
TEST(Nuts, BananaMomentsWithinMcse) {
  const double b = 0.5, s = 1.0;
  testing::Banana target(b, s);
  ExpectBananaMoments(RunChains(target, Eigen::VectorXd::Zero(2), Options(1000, 2000, 41), nullptr, nullptr), b, s);
}

// A posterior piled against a bound, sampled through the softplus lower bound
// (C_D0's transform; scale 0.001 against the half-normal's 0.0012, as on the
// bundled real climb): the moments of x within MCSE and no divergence from any
// of 5 seeds. Under exp the far side is the log of a half-normal, whose
// curvature grows as x^2 / s^2: the same seeds diverge (34 times in all when
// measured, 1-16 per run), which shows the target tells the two apart.
TEST(Nuts, PiledAgainstABoundThroughTheSoftplus) {
  const double s = 0.0012;
  int div_exp = 0;
  for (const auto& [softplus, t] : {std::pair{true, Bijection::SoftplusLowerBound(0.0, 0.001)},
                                    std::pair{false, Bijection::LowerBound(0.0)}}) {
    testing::HalfNormalThrough target(s, t);
    for (uint64_t seed : {61, 62, 63, 64, 65}) {
      const SampleResult r =
          RunChains(target, Eigen::VectorXd::Constant(1, t.Inverse(s)), Options(500, 2000, seed), nullptr, nullptr);
      for (const ChainResult& c : r.chains) ASSERT_TRUE(c.error.empty()) << c.error;
      if (!softplus) {
        div_exp += r.TotalDivergent();
        continue;
      }
      const Eigen::MatrixXd x = Derived(r, [&](const auto& u) { return t.Value(u(0)); });
      EXPECT_EQ(r.TotalDivergent(), 0) << seed;
      EXPECT_LT(ZScore(x, s * std::sqrt(2.0 / M_PI)), kZ) << seed;
      EXPECT_LT(ZScore(x.array().square().matrix(), s * s), kZ) << seed;
      EXPECT_LT(RankRhat(x), 1.01) << seed;
    }
  }
  EXPECT_GT(div_exp, 0);
}

TEST(Nuts, MaxDepthIsCountedAsSaturation) {
  testing::DiagNormal target(Eigen::VectorXd::Ones(3));
  SamplerOptions o = Options(0, 50, 5);
  o.max_depth = 1;
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(3), o, nullptr, nullptr);
  const int col = r.StatIndex("treedepth__");
  for (const ChainResult& c : r.chains) {
    EXPECT_LE(c.stats.col(col).maxCoeff(), 1.0);
    EXPECT_EQ(c.num_max_depth, static_cast<int>((c.stats.col(col).array() >= 1.0).count()));
  }
}

TEST(Nuts, RejectsBadConstruction) {
  testing::DiagNormal target(Eigen::VectorXd::Ones(2));
  NutsOptions o;
  o.max_depth = 0;
  EXPECT_THROW(NutsSampler(target, o), std::invalid_argument);
  NutsSampler ok(target, {});
  EXPECT_THROW(ok.SetInverseMetricDiag(Eigen::VectorXd::Ones(3)), std::invalid_argument);
  Eigen::MatrixXd not_spd(2, 2);
  not_spd << 1, 2, 2, 1;
  EXPECT_THROW(ok.SetInverseMetricDense(not_spd), std::invalid_argument);
}

// The Gaussian-split integrator (split HMC around a reference Gaussian) leaves
// the target unchanged: moments within MCSE on the same targets as leapfrog.
SamplerOptions SplitOptions(int warmup, int draws, uint64_t seed) {
  SamplerOptions o = Options(warmup, draws, seed);
  o.integrator = SamplerOptions::kGaussianSplit;
  return o;
}

void ExpectDiagNormalMoments(const SampleResult& r, const Eigen::VectorXd& mu, const Eigen::VectorXd& sd) {
  for (const ChainResult& c : r.chains) ASSERT_TRUE(c.error.empty()) << c.error;
  double max_z_mean = 0, max_z_var = 0;
  for (int i = 0; i < mu.size(); ++i) {
    const Eigen::MatrixXd x = r.ParameterDraws(i);
    max_z_mean = std::max(max_z_mean, ZScore(x, mu[i]));
    max_z_var = std::max(max_z_var, ZScore((x.array() - mu[i]).square().matrix(), sd[i] * sd[i]));
    EXPECT_LT(RankRhat(x), 1.01) << i;
  }
  EXPECT_LT(max_z_mean, kZ);
  EXPECT_LT(max_z_var, kZ);
}

// With the reference equal to the target the split flow is exact: every
// state has the starting energy and the step size sits at its cap (1 rad), so
// a tree of depth 2 or 3 (3 or 7 steps) reaches the U-turn after about pi;
// leapfrog on the same 100-D normal needs step 0.46 and more steps.
TEST(NutsSplit, ExactReferenceIsSampledWithoutEnergyError) {
  const int dim = 100;
  testing::DiagNormal target(Eigen::VectorXd::Ones(dim));
  SamplerOptions o = SplitOptions(200, 1000, 12);
  o.adapt_metric = false;  // the reference stays N(0, I), the target itself
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(dim), o, nullptr, nullptr);
  ExpectDiagNormalMoments(r, Eigen::VectorXd::Zero(dim), Eigen::VectorXd::Ones(dim));
  EXPECT_GT(MeanStat(r, "accept_stat__"), 0.999);
  for (const ChainResult& c : r.chains) EXPECT_DOUBLE_EQ(c.adaptation.step_size, NutsOptions{}.max_split_step_size);
  EXPECT_LE(r.StatDraws("treedepth__").maxCoeff(), 3.0);
  const SampleResult leap = RunChains(target, Eigen::VectorXd::Zero(dim), Options(200, 1000, 12), nullptr, nullptr);
  std::cout << "[100-D normal, exact reference] leapfrogs/draw split " << MeanStat(r, "n_leapfrog__") << ", leapfrog "
            << MeanStat(leap, "n_leapfrog__") << "\n";
  EXPECT_LT(MeanStat(r, "n_leapfrog__"), MeanStat(leap, "n_leapfrog__"));
}

// A reference that is learnt in warm-up (mean and variance of the windows):
// the target has shifted means and unequal scales; the split integrator needs
// fewer gradients per draw than leapfrog on the same target.
TEST(NutsSplit, LearntReferenceGivesTheMomentsWithFewerGradients) {
  const int dim = 50;
  Eigen::VectorXd sd(dim), mu(dim);
  for (int i = 0; i < dim; ++i) {
    sd[i] = 0.5 + 1.5 * i / (dim - 1.0);
    mu[i] = 1.0 - 0.04 * i;
  }
  testing::Gaussian target(mu, Eigen::MatrixXd(sd.array().square().matrix().asDiagonal()));
  const SampleResult split = RunChains(target, Eigen::VectorXd::Zero(dim), SplitOptions(500, 1000, 13), nullptr, nullptr);
  ExpectDiagNormalMoments(split, mu, sd);
  const SampleResult leap = RunChains(target, Eigen::VectorXd::Zero(dim), Options(500, 1000, 13), nullptr, nullptr);
  const double l_split = MeanStat(split, "n_leapfrog__"), l_leap = MeanStat(leap, "n_leapfrog__");
  std::cout << "[50-D scaled normal] leapfrogs/draw split " << l_split << ", leapfrog " << l_leap << "\n";
  EXPECT_LT(l_split, 0.8 * l_leap);
}

// With a reference tolerance the windows replace the reference only where it
// is far off: 19 coordinates N(0, 1) keep the initial N(0, 1) exactly, the one
// that is N(5, 3^2) gets the window's mean and variance.
TEST(NutsSplit, ReferenceToleranceMovesOnlyTheCoordinatesThatDiffer) {
  const int dim = 20;
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(dim), sd = Eigen::VectorXd::Ones(dim);
  mu[7] = 5.0;
  sd[7] = 3.0;
  testing::Gaussian target(mu, Eigen::MatrixXd(sd.array().square().matrix().asDiagonal()));
  SamplerOptions o = SplitOptions(500, 1000, 14);
  o.reference_tolerance = 4.0;
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(dim), o, nullptr, nullptr);
  ExpectDiagNormalMoments(r, mu, sd);
  for (const ChainResult& c : r.chains) {
    const Eigen::VectorXd& s = c.adaptation.inv_metric_diag;
    for (int i = 0; i < dim; ++i) {
      if (i == 7) {
        EXPECT_GT(s[i], 4.0) << "the far-off coordinate takes the window's variance (9)";
      } else {
        EXPECT_EQ(s[i], 1.0) << i;
      }
    }
  }
}

TEST(NutsSplit, CorrelatedGaussianMomentsWithinMcse) {
  const double rho = 0.9;
  Eigen::MatrixXd cov(2, 2);
  cov << 1.0, rho, rho, 1.0;
  Eigen::VectorXd mu(2);
  mu << 1.0, -2.0;
  testing::Gaussian target(mu, cov);
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(2), SplitOptions(1000, 2000, 22), nullptr, nullptr);
  for (const ChainResult& c : r.chains) ASSERT_TRUE(c.error.empty()) << c.error;
  for (int i = 0; i < 2; ++i) {
    const Eigen::MatrixXd x = r.ParameterDraws(i);
    EXPECT_LT(ZScore(x, mu[i]), kZ) << "mean " << i;
    EXPECT_LT(ZScore((x.array() - mu[i]).square().matrix(), 1.0), kZ) << "variance " << i;
  }
  const Eigen::MatrixXd cross = Derived(r, [&](const Eigen::RowVectorXd& t) { return (t[0] - mu[0]) * (t[1] - mu[1]); });
  EXPECT_LT(ZScore(cross, rho), kZ) << "covariance";
}

// Split HMC is at its weakest in the tails of a non-Gaussian target, where the
// remainder's gradient grows (on the banana b = 1, s = 0.5 it diverges several
// times as often as leapfrog, and both lose the tails); a mild banana checks
// that it samples the right distribution.
TEST(NutsSplit, BananaMomentsWithinMcse) {
  const double b = 0.25, s = 1.0;
  testing::Banana target(b, s);
  ExpectBananaMoments(RunChains(target, Eigen::VectorXd::Zero(2), SplitOptions(1000, 2000, 42), nullptr, nullptr), b, s);
}

TEST(NutsSplit, FunnelCountsDivergencesWithoutCrashing) {
  testing::Funnel target(10);
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(10), SplitOptions(500, 1000, 32), nullptr, nullptr);
  for (const ChainResult& c : r.chains) {
    ASSERT_TRUE(c.error.empty()) << c.error;
    EXPECT_TRUE(c.draws.allFinite());
    EXPECT_TRUE(std::isfinite(c.adaptation.step_size));
  }
  EXPECT_GT(r.TotalDivergent(), 0);
}

TEST(NutsSplit, NeedsTheDiagonalMetric) {
  testing::DiagNormal target(Eigen::VectorXd::Ones(2));
  NutsOptions o;
  o.integrator = NutsOptions::kGaussianSplit;
  o.dense_metric = true;
  EXPECT_THROW(NutsSampler(target, o), std::invalid_argument);
  SamplerOptions so = SplitOptions(10, 10, 1);
  so.metric = SamplerOptions::kDense;
  std::string why;
  EXPECT_FALSE(so.Validate(&why));
  EXPECT_NE(why.find("diagonal"), std::string::npos) << why;
}

TEST(Metropolis, Normal5DMomentsWithinMcse) {
  Eigen::VectorXd sd(5);
  sd << 1.0, 2.0, 0.5, 3.0, 0.1;
  testing::DiagNormal target(sd);
  SamplerOptions o = Options(2000, 5000, 51);
  o.algorithm = SamplerOptions::kMetropolis;
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(5), o, nullptr, nullptr);
  ASSERT_EQ(r.stat_names.front(), "lp__");
  ASSERT_EQ(r.StatIndex("accept_stat__"), 1);
  for (const ChainResult& c : r.chains) {
    ASSERT_TRUE(c.error.empty()) << c.error;
    // The warm-up proposal variance recovers the target variances (to ~20%).
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(c.adaptation.inv_metric_diag[i] / (sd[i] * sd[i]), 1.0, 0.3) << i;
  }
  for (int i = 0; i < 5; ++i) {
    const Eigen::MatrixXd x = r.ParameterDraws(i);
    EXPECT_LT(ZScore(x, 0.0), kZ) << "mean " << i;
    EXPECT_LT(ZScore(x.array().square().matrix(), sd[i] * sd[i]), kZ) << "variance " << i;
    EXPECT_LT(RankRhat(x), 1.02) << i;
  }
  const double accept = MeanStat(r, "accept_stat__");
  std::cout << "[RWM 5-D] mean accept_stat " << accept << ", bulk ESS x1 " << EssBulk(r.ParameterDraws(0))
            << ", scale " << r.chains[0].adaptation.step_size << "\n";
  EXPECT_NEAR(accept, 0.234, 0.05);  // warm-up target; accept_stat = min(1, ratio) estimates the rate
}

}  // namespace
}  // namespace ste::mcmc
