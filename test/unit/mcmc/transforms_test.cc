// Bijections: round trips and log|Jacobian| against numerical derivatives.
#include "ste/mcmc/transforms.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace ste::mcmc {
namespace {

// Central difference of f at u.
template <typename F>
double NumDiff(F f, double u, double h = 1e-5) {
  return (f(u + h) - f(u - h)) / (2.0 * h);
}

void CheckBijection(const Bijection& b, const std::vector<double>& us) {
  for (double u : us) {
    const double x = b.Value(u);
    ASSERT_TRUE(std::isfinite(x)) << u;
    if (b.lower_bounded_only()) {
      EXPECT_GT(x, b.lo);
    }
    if (b.bounded()) {
      EXPECT_GT(x, b.lo);
      EXPECT_LT(x, b.hi);
    }
    // Round trip u -> x -> u.
    EXPECT_NEAR(b.Inverse(x), u, 1e-9 * std::max(1.0, std::abs(u))) << u;
    // dx/du and log|dx/du|.
    const double dxdu_num = NumDiff([&](double v) { return b.Value(v); }, u);
    EXPECT_NEAR(b.DxDu(u), dxdu_num, 1e-7 * std::max(1.0, std::abs(dxdu_num))) << u;
    EXPECT_NEAR(b.LogJacobian(u), std::log(std::abs(b.DxDu(u))), 1e-12 * std::max(1.0, std::abs(u))) << u;
    EXPECT_NEAR(b.LogJacobian(u), std::log(std::abs(dxdu_num)), 1e-6) << u;
    // d logJ / du.
    const double dlj_num = NumDiff([&](double v) { return b.LogJacobian(v); }, u);
    EXPECT_NEAR(b.DLogJacobianDu(u), dlj_num, 1e-7) << u;
    // -d^2 logJ / du^2.
    const double curv_num = -NumDiff([&](double v) { return b.DLogJacobianDu(v); }, u);
    EXPECT_NEAR(b.NegLogJacobianCurvature(u), curv_num, 1e-7) << u;
  }
}

TEST(Transforms, Identity) { CheckBijection(Bijection::Identity(), {-3.0, 0.0, 2.5}); }

TEST(Transforms, LowerBound) {
  CheckBijection(Bijection::LowerBound(0.0), {-5.0, -1.0, 0.0, 0.7, 3.0});
  CheckBijection(Bijection::LowerBound(-2.5), {-5.0, 0.0, 4.0});
}

TEST(Transforms, SoftplusLowerBound) {
  // Both branches of the softplus, the exponential regime (u << 0) and the
  // linear one (u >> 0, where x - lo = c u to within c exp(-u)).
  CheckBijection(Bijection::SoftplusLowerBound(0.0, 0.001), {-12.0, -3.0, -0.5, 0.0, 0.5, 3.0, 12.0, 30.0});
  CheckBijection(Bijection::SoftplusLowerBound(-2.5, 4.0), {-6.0, 0.0, 6.0});
  const Bijection b = Bijection::SoftplusLowerBound(0.0, 0.001);
  // log(1 + e^u) = u + e^-u - e^-2u / 2 + ... for large u, e^u - e^2u / 2 + ... for very negative u.
  EXPECT_NEAR(b.Value(25.0), 0.001 * (25.0 + std::exp(-25.0)), 1e-15 * 0.025);
  EXPECT_NEAR(b.Value(-20.0), 0.001 * (std::exp(-20.0) - 0.5 * std::exp(-40.0)), 1e-15 * 2.1e-12);
  EXPECT_NEAR(b.Value(0.0), 0.001 * std::log(2.0), 1e-18);
}

TEST(Transforms, Interval) {
  CheckBijection(Bijection::Interval(0.5, 1.2), {-8.0, -2.0, -0.3, 0.0, 0.4, 2.0, 8.0});
  CheckBijection(Bijection::Interval(-10.0, 30.0), {-5.0, 0.0, 5.0});
}

TEST(Transforms, ProbitInterval) {
  // Round trips to 1e-9 and central differences of x need the tails of Phi
  // resolved in double: |u| <= 4 for the narrow interval.
  CheckBijection(Bijection::ProbitInterval(0.85, 0.99), {-4.0, -2.0, -0.3, 0.0, 0.4, 2.0, 4.0});
  CheckBijection(Bijection::ProbitInterval(-10.0, 30.0), {-3.0, 0.0, 3.0});
}

// A uniform prior on (lo, hi) times the probit's Jacobian is exactly the
// standard normal density in u: log J(u) - log(hi - lo) = log phi(u).
TEST(Transforms, ProbitMapsAUniformPriorToTheStandardNormal) {
  const Bijection b = Bijection::ProbitInterval(0.85, 0.99);
  for (double u : {-3.0, -1.0, 0.0, 0.5, 2.5}) {
    const double log_phi = -0.5 * u * u - 0.5 * std::log(2.0 * M_PI);
    EXPECT_NEAR(b.LogJacobian(u) - std::log(0.99 - 0.85), log_phi, 1e-14) << u;
  }
  // Phi(0) = 1/2, Phi(1) = 0.841344746068543 (table value).
  EXPECT_NEAR(b.Value(0.0), 0.92, 1e-15);
  EXPECT_NEAR(b.Value(1.0), 0.85 + 0.14 * 0.841344746068543, 1e-14);
  EXPECT_NEAR(b.Value(-1.0), 0.85 + 0.14 * (1 - 0.841344746068543), 1e-14);
}

TEST(Transforms, ProbitSaturatesAtTheBoundsWithoutLeavingThem) {
  const ProbitIntervalTransform t{0.85, 0.99};
  for (double u : {-60.0, -40.0, 9.0, 40.0}) {
    const double x = t.Value(u);
    EXPECT_GE(x, 0.85) << u;
    EXPECT_LE(x, 0.99) << u;
    EXPECT_TRUE(std::isfinite(t.LogJacobian(u)));
    EXPECT_TRUE(std::isfinite(t.DxDu(u)));
  }
}

TEST(Transforms, IntervalIsStableInTheTails) {
  const IntervalTransform t{0.0, 1.0};
  for (double u : {-800.0, -50.0, 50.0, 800.0}) {
    EXPECT_TRUE(std::isfinite(t.LogJacobian(u))) << u;
    EXPECT_NEAR(t.LogJacobian(u), -std::abs(u), 1e-12 * std::abs(u)) << u;
    EXPECT_TRUE(std::isfinite(t.Value(u)));
    EXPECT_TRUE(std::isfinite(t.DLogJacobianDu(u)));
  }
  EXPECT_DOUBLE_EQ(Logistic(0.0), 0.5);
  EXPECT_NEAR(LogLogistic(-40.0), -40.0, 1e-15);
  EXPECT_NEAR(t.Inverse(1e-12), std::log(1e-12), 1e-9);
}

TEST(Transforms, DensityChangeOfVariablesIntegratesToOne) {
  // x ~ Uniform(2, 5): p_u(u) = (1/3) |dx/du| must integrate to 1 over R.
  const Bijection b = Bijection::Interval(2.0, 5.0);
  double sum = 0.0;
  const double h = 1e-3;
  for (double u = -40.0; u < 40.0; u += h) sum += std::exp(std::log(1.0 / 3.0) + b.LogJacobian(u)) * h;
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // x ~ Exponential(1) on (0, inf) through exp.
  const Bijection e = Bijection::LowerBound(0.0);
  sum = 0.0;
  for (double u = -40.0; u < 5.0; u += h) sum += std::exp(-e.Value(u) + e.LogJacobian(u)) * h;
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // x ~ Exponential(1 / 0.002) through the softplus of scale 0.001 (u up to 40: x = 0.04, 20 means out).
  const Bijection s = Bijection::SoftplusLowerBound(0.0, 0.001);
  sum = 0.0;
  for (double u = -40.0; u < 40.0; u += h) sum += std::exp(std::log(500.0) - 500.0 * s.Value(u) + s.LogJacobian(u)) * h;
  EXPECT_NEAR(sum, 1.0, 1e-6);
}

}  // namespace
}  // namespace ste::mcmc
