// STE residual functors: a hand-computed Delta C_D, and every autodiff cost
// against central finite differences (ceres::GradientChecker) at ordinary and
// edge points.
#include "ste/model/residuals.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "ste/aircraft/aircraft_db.h"
#include "gradient_check_util.h"
#include "test_util.h"

namespace ste::model {
namespace {
using test_support::ExpectGradientOk;

AeroContext B744Context(physics::ThrustForm form = physics::ThrustForm::kSmooth) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("B744");
  AeroContext c;
  c.wing_area_m2 = ac.wing_area_m2;
  c.aspect_ratio = ac.aspect_ratio;
  c.thrust = ac.MakeThrust(form);
  return c;
}

TEST(PaperDragResidual, MatchesHandComputation) {
  const AeroContext ctx = B744Context(physics::ThrustForm::kExact);
  // State: 150 m/s, 0.2 m/s^2, 8 m/s climb, 5 K above ISA at 2000 m, gamma from VS/V.
  const double v = 150, a = 0.2, vs = 8, h = 2000, tau = 288.15 - 0.0065 * 2000 + 5, gamma = std::asin(vs / v);
  const double polar[2] = {0.025, 0.9}, mass[1] = {300000}, x[6] = {v, a, vs, tau, h, gamma};
  // Independent arithmetic of eq. 9-14 (troposphere pressure formula written out).
  const double p = 101325.0 * std::pow(1 - 0.0065 * h / 288.15, 9.80665 / (0.0065 * 287.05287));
  const double rho = p / (287.05287 * tau);
  const double qs = 0.5 * rho * v * v * 525.6;
  const double thrust = ctx.thrust.Climb(v, h, vs, 5.0);  // validated against OpenAP in thrust_test
  const double cd = (thrust - 300000 * a - 300000 * 9.80665 * vs / v) / qs;
  const double cl = 300000 * 9.80665 * std::cos(gamma) / qs;
  const double cd_star = 0.025 + cl * cl / (M_PI * 7.891 * 0.9);
  PaperDragResidual f(ctx, 0.005);
  double r;
  ASSERT_TRUE(f(polar, mass, x, &r));
  EXPECT_TRUE(test::NearRel(r, (cd - cd_star) / 0.005, 1e-10));
  // And a sanity magnitude: a B744 climbing at 150 m/s has C_L near 0.9 here.
  EXPECT_GT(cl, 0.5);
  EXPECT_LT(cl, 1.2);
}

TEST(PaperDragResidual, RejectsImplausibleStates) {
  PaperDragResidual f(B744Context(), 0.005);
  const double polar[2] = {0.025, 0.9}, mass[1] = {300000};
  double r;
  const double neg_speed[6] = {-5, 0, 5, 280, 2000, 0.05};
  EXPECT_FALSE(f(polar, mass, neg_speed, &r));
  const double space[6] = {150, 0, 5, 280, 25000, 0.05};
  EXPECT_FALSE(f(polar, mass, space, &r));
}

TEST(ResidualGradients, PaperDragAtOrdinaryAndEdgePoints) {
  const AeroContext ctx = B744Context();
  const double tau0 = 288.15;
  // Ordinary point; near the 10 000 ft thrust segment boundary; ROC near 0;
  // e at its bounds; heavy and light masses.
  const std::vector<std::vector<double>> states = {
      {150, 0.2, 8, tau0 - 13, 2000, 0.053},  {160, 0.0, 6, tau0 - 19.8, 3048, 0.0375},
      {140, 0.5, 1e-4, tau0 - 6, 900, 1e-6},  {130, -0.3, 12, tau0 - 10, 1500, 0.09}};
  for (const auto& s : states)
    for (double e : {0.85, 0.92, 0.99})
      for (double m : {182400.0, 396800.0}) {
        const double step = std::fabs(s[2]) < 1e-3 ? 1e-7 : 0.0;  // VS near 0: stay inside the |ROC| bend
        ExpectGradientOk(PaperDragResidual::Create(ctx, 0.005), {{0.025, e}, {m}, s}, step, {{2, 2}});
      }
}

TEST(ResidualGradients, KinematicDragAtOrdinaryAndEdgePoints) {
  const AeroContext ctx = B744Context();
  for (double h : {1500.0, 3047.0, 3048.0})
    for (double dh : {8.0, 1e-5})
      for (double tau_obs : {-1.0, 275.0}) {
        ExpectGradientOk(KinematicDragResidual::Create(ctx, 0.005, 1.0, 120.0, tau_obs, 3.0),
                         {{0.025, 0.9}, {300000}, {h - dh, 149.8}, {h, 150.0}, {h + dh, 150.3}},
                         dh < 1e-3 ? 1e-7 : 0.0, {{2, 0}, {4, 0}});
      }
}

// The kinematic residual in air 15 K warmer than standard, rolled 25 deg: written out
// by hand, with the geometric climb rate from the hypsometric equation (the altitude
// gained between the two pressure levels the aircraft passes) and the lift n m g cos(gamma).
TEST(KinematicDragResidual, GeometricClimbRateAndRollAsHandComputed) {
  const AeroContext ctx = B744Context(physics::ThrustForm::kExact);
  const double h = 2000, dh = 8, v = 150, dt = 1.0, dT = 15.0, roll = 25 * M_PI / 180;
  const double t_std = 288.15 - 0.0065 * h, tau = t_std + dT, mass = 300000, burned = 120;
  // Hypsometric thickness of the layer h - dh .. h + dh at the mean temperature tau.
  auto pressure = [](double z) { return 101325.0 * std::pow(1 - 0.0065 * z / 288.15, 9.80665 / (0.0065 * 287.05287)); };
  const double thickness = 287.05287 * tau / 9.80665 * std::log(pressure(h - dh) / pressure(h + dh));
  const double climb = thickness / (2 * dt);  // geometric, m/s
  EXPECT_NEAR(climb / (dh / dt), tau / t_std, 1e-6);  // 5.6 % more than the altimeter shows
  const double accel = (150.3 - 149.8) / (2 * dt), m = mass - burned;
  const double rho = pressure(h) / (287.05287 * tau), qs = 0.5 * rho * v * v * 525.6;
  const double thrust = ctx.thrust.Climb(v, h, climb, dT);
  const double cd = (thrust - m * accel - m * 9.80665 * climb / v) / qs;
  const double gamma = std::asin(climb / v);
  const double cl = m * 9.80665 * std::cos(gamma) / std::cos(roll) / qs;
  const double cd_star = 0.025 + cl * cl / (M_PI * 7.891 * 0.9);
  const double polar[2] = {0.025, 0.9}, mass_b[1] = {mass};
  const double prev[2] = {h - dh, 149.8}, cur[2] = {h, v}, next[2] = {h + dh, 150.3};
  for (double tau_obs : {tau, -1.0}) {  // observed, or ISA + dT: the same air
    KinematicDragResidual f(ctx, 0.005, dt, burned, tau_obs, dT, 0.0, 1.0 / std::cos(roll));
    double r;
    ASSERT_TRUE(f(polar, mass_b, prev, cur, next, &r));
    EXPECT_TRUE(test::NearRel(r, (cd - cd_star) / 0.005, 1e-6)) << r << " vs " << (cd - cd_star) / 0.005;
  }
}

TEST(ResidualGradients, KinematicDragWithRollAndTemperature) {
  const AeroContext ctx = B744Context();
  for (double tau_obs : {-1.0, 296.0})
    for (double n : {1.0, 1.0 / std::cos(30 * M_PI / 180)}) {
      ExpectGradientOk(KinematicDragResidual::Create(ctx, 0.005, 1.0, 120.0, tau_obs, 10.0, 0.02, n),
                       {{0.025, 0.9}, {300000}, {1992, 149.8}, {2000, 150.0}, {2008, 150.3}});
      ExpectGradientOk(KinematicLevelDragResidual::Create(ctx, 0.005, 1.0, 120.0, tau_obs, 10.0, 0.02, n),
                       {{0.025, 0.9}, {300000}, {1992, 149.8}, {2000, 150.0}, {2008, 150.3}, {1.2}});
    }
}

TEST(ResidualGradients, PriorsObservationsAndSmoothness) {
  const double mean6[6] = {150, 0.1, 8, 275, 2000, 0.05}, sd6[6] = {5, 0.5, 2, 2, 20, 0.035};
  ExpectGradientOk(NormalPrior<6>::Create(mean6, sd6), {{151, 0.0, 7, 276, 1990, 0.06}});
  const double mean2[2] = {0.02, 0}, sd2[2] = {0.1, 0};
  ExpectGradientOk(NormalPrior<2>::Create(mean2, sd2), {{0.03, 0.9}});
  ExpectGradientOk(TiedMassResidual::Create(150.0, 500.0), {{300000}, {299700}});
  ExpectGradientOk(VerticalRateObservation::Create(8.0, 0.6, 1.0), {{1990, 150}, {2007, 151}});
  ExpectGradientOk(TrajectorySmoothness::Create(1.0, 0.25, 0.08), {{1990, 150}, {1999, 150.4}, {2007, 151}});
}

TEST(NormalPrior, SkipsElementsWithoutSigma) {
  const double mean[2] = {0.02, 0}, sd[2] = {0.1, 0};
  NormalPrior<2> p(mean, sd);
  const double x[2] = {0.05, 0.9};
  double r[2];
  ASSERT_TRUE(p(x, r));
  EXPECT_DOUBLE_EQ(r[0], 0.3);
  EXPECT_DOUBLE_EQ(r[1], 0.0);
}

TEST(TrajectorySmoothness, WeightsFollowRandomWalkVariance) {
  // Second difference of 1 m over dt = 2 s: (1 / 2) / (sd sqrt(2)).
  TrajectorySmoothness s(2.0, 0.25, 0.08);
  const double a[2] = {0, 0}, b[2] = {0, 0}, c[2] = {1, 1};
  double r[2];
  s(a, b, c, r);
  EXPECT_NEAR(r[0], 0.5 / (0.25 * std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(r[1], 0.5 / (0.08 * std::sqrt(2.0)), 1e-12);
}

// The width-4 air evaluation carried to 9 parameters by the chain rule must
// equal the air differentiated directly at width 9, at points on each side of
// the thrust model's segment blends (6,400 and 10,000 ft) and in between.
TEST(EvaluateAir, ReducedWidthMatchesFullWidthJets) {
  const AeroContext ctx = B744Context();
  using J9 = ceres::Jet<double, 9>;
  for (double h_m : {1200.0, 2100.0, 3000.0, 3500.0, 9500.0}) {
    // Inputs that depend on several parameters, as in the kinematic model
    // (vertical speed from two altitudes, temperature from altitude).
    const J9 h = J9(h_m, 4) + 0.3 * J9(0.0, 0);
    const J9 v = J9(150.0 + h_m / 100.0, 5) - 0.7 * J9(0.0, 1);
    const J9 vs = 0.5 * (J9(h_m + 12.0, 6) - J9(h_m, 2));
    const J9 tau = physics::IsaAtmosphere::Temperature(h, 3.0) + J9(0.0, 8);
    const StepAir<J9> fast = EvaluateAir(ctx, v, vs, tau, h);
    const StepAir<J9> full = EvaluateAirDirect(ctx, v, vs, tau, h);
    for (auto [a, b] : {std::pair{fast.rho, full.rho}, {fast.qs_N, full.qs_N}, {fast.thrust_N, full.thrust_N}}) {
      // The values are the same operations in both widths; with multiply-add
      // contraction (-march=native) the compiler may fuse them differently in
      // each instantiation, a few ulps apart.
      EXPECT_NEAR(a.a, b.a, 1e-14 * std::fabs(b.a));
      for (int i = 0; i < 9; ++i) EXPECT_NEAR(a.v[i], b.v[i], 1e-12 * (std::fabs(b.v[i]) + std::fabs(b.a))) << i;
    }
  }
}

}  // namespace
}  // namespace ste::model
