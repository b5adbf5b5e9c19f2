// Local polynomial fits: exactness on polynomials, noise formula, angle unwrapping.
#include "ste/trajectory/smoothing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ste::trajectory {
namespace {

TEST(Smoothing, QuadraticOnIrregularSamplesIsExact) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<double> t, y;
  for (int i = 0; i < 200; ++i) {
    t.push_back(1.6e9 + i + jitter(rng));  // epoch-sized origin: the fit centres internally
    const double u = t.back() - 1.6e9;
    y.push_back(500.0 + 10.0 * u + 0.02 * u * u);
  }
  std::vector<double> te;
  for (int i = 10; i < 190; i += 7) te.push_back(1.6e9 + i + 0.5);
  LocalFitOptions o;
  o.window_s = 15.0;
  const auto fits = LocalPolynomialFit(t, y, te, o);
  for (size_t k = 0; k < te.size(); ++k) {
    const double u = te[k] - 1.6e9;
    ASSERT_GT(fits[k].n, 10);
    EXPECT_NEAR(fits[k].value, 500.0 + 10.0 * u + 0.02 * u * u, 1e-6);
    EXPECT_NEAR(fits[k].d1, 10.0 + 0.04 * u, 1e-9);
    EXPECT_NEAR(fits[k].d2, 0.04, 1e-9);
  }
}

TEST(Smoothing, CubicNeedsOrderThree) {
  std::vector<double> t, y;
  for (int i = 0; i <= 60; ++i) {
    t.push_back(i);
    y.push_back(0.001 * i * i * i);
  }
  const std::vector<double> te = {30.0};
  EXPECT_NEAR(LocalPolynomialDerivative(t, y, te, 20.0, 3)[0], 0.003 * 900, 1e-9);
  // Order 2 on a cubic: derivative bias c3 * sum t^4 / sum t^2 (= 0.001 * 1958 / 55 * ... ), not zero.
  double s2 = 0, s4 = 0;
  for (int k = -10; k <= 10; ++k) { s2 += k * k; s4 += double(k) * k * k * k; }
  EXPECT_NEAR(LocalPolynomialDerivative(t, y, te, 20.0, 2)[0], 0.003 * 900 + 0.001 * s4 / s2, 1e-9);
}

TEST(Smoothing, NanSkippedAndWindowWidens) {
  std::vector<double> t = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  std::vector<double> y;
  for (double x : t) y.push_back(3.0 * x);
  y[5] = std::nan("");
  const auto d = LocalPolynomialDerivative(t, y, {5.0}, 2.0, 2);  // 2 finite samples in +-1 s: widened
  EXPECT_NEAR(d[0], 3.0, 1e-12);
  LocalFitOptions o;
  o.window_s = 1.0;
  o.max_window_s = 1.0;
  const auto f = LocalPolynomialFit(t, y, {5.0}, o);
  EXPECT_EQ(f[0].n, 0);
  EXPECT_TRUE(std::isnan(f[0].d1));
}

// A reception gap: the nearest samples of a point inside it lie on one side, the
// last ones stale (a value repeated while no new message came). The window
// widens until it holds samples on both sides, so the fit interpolates across
// the gap instead of extrapolating the stale tail (by tens of metres here;
// hundreds on a simulated climb with quantised altitude).
TEST(Smoothing, AGapIsBridgedFromBothSides) {
  std::vector<double> t, y;
  for (int i = 0; i <= 50; ++i) t.push_back(i), y.push_back(i <= 46 ? 10.0 * i : 460.0);  // stale from 47 s
  for (int i = 74; i <= 120; ++i) t.push_back(i), y.push_back(10.0 * i);
  LocalFitOptions o;
  o.window_s = 10.0;
  o.order = 2;
  o.max_window_s = 60.0;
  // At 54 s the 4 nearest samples (47-50 s) are all stale: a fit from them
  // alone reads 460 m and a climb rate of 0. From both sides: 526 m and 9.9 m/s
  // (least squares over 30-77 s; the truth is 540 m and 10 m/s).
  const auto f = LocalPolynomialFit(t, y, {54.0}, o);
  ASSERT_GT(f[0].n, 0);
  EXPECT_NEAR(f[0].value, 540.0, 20.0);
  EXPECT_NEAR(f[0].d1, 10.0, 1.0);
  // At the ends of the data a fit is one-sided, and the window does not widen for it.
  const auto end = LocalPolynomialFit(t, y, {120.0}, o);
  EXPECT_NEAR(end[0].value, 1200.0, 1e-9);
  EXPECT_LE(end[0].n, 12);
}

TEST(Smoothing, RejectsBadArguments) {
  EXPECT_THROW(LocalPolynomialDerivative({0, 1}, {0}, {0}, 1.0), std::invalid_argument);
  EXPECT_THROW(LocalPolynomialDerivative({0, 0, 1}, {0, 0, 1}, {0}, 1.0), std::invalid_argument);
  EXPECT_THROW(LocalPolynomialDerivative({0, 1, 2}, {0, 0, 1}, {0}, 1.0, 4), std::invalid_argument);
  EXPECT_THROW(LocalPolynomialDerivative({0, 1, 2}, {0, 0, 1}, {0}, 0.0), std::invalid_argument);
}

TEST(Smoothing, DerivativeNoiseMatchesMonteCarlo) {
  // sigma / sqrt(sum t_k^2): for dt = 1 s, W = 20 s, sum k^2 (k = -10..10) = 770.
  EXPECT_NEAR(LocalDerivativeNoise(1.0, 1.0, 20.0), 1.0 / std::sqrt(770.0), 1e-12);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> t;
  for (int i = 0; i <= 20; ++i) t.push_back(i);
  double s2 = 0.0;
  const int n = 4000;
  for (int r = 0; r < n; ++r) {
    std::vector<double> y;
    for (size_t i = 0; i < t.size(); ++i) y.push_back(noise(rng));
    const double d = LocalPolynomialDerivative(t, y, {10.0}, 20.0, 2)[0];
    s2 += d * d;
  }
  EXPECT_NEAR(std::sqrt(s2 / n), LocalDerivativeNoise(1.0, 1.0, 20.0), 0.05 * LocalDerivativeNoise(1.0, 1.0, 20.0));
}

TEST(Smoothing, UnwrapAngles) {
  const double d = M_PI / 180.0;
  const auto u = UnwrapAngles({350 * d, 355 * d, std::nan(""), 2 * d, 10 * d, 355 * d});
  EXPECT_NEAR(u[1], 355 * d, 1e-12);
  EXPECT_TRUE(std::isnan(u[2]));
  EXPECT_NEAR(u[3], 362 * d, 1e-12);
  EXPECT_NEAR(u[4], 370 * d, 1e-12);
  EXPECT_NEAR(u[5], 355 * d, 1e-12);
}

}  // namespace
}  // namespace ste::trajectory
