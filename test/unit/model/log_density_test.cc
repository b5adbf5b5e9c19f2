// The sampler's log density is the negative Ceres cost plus the transforms'
// log-Jacobians, its gradient matches central differences, and the
// Laplace-whitened coordinates are an exact linear change of variables.
#include "ste/model/log_density.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ste/fit/map_fit.h"
#include "ste/fit/posterior.h"
#include "ste/mcmc/gradient_check.h"
#include "ste/model/laplace_preconditioner.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"
#include "sim_util.h"

namespace ste::model {
namespace {

SteModel SmallModel(ModelKind kind, double floor_ft = 6000, double ceiling_ft = 7000) {
  ModelOptions mo;
  mo.SetKind(kind);
  return BuildSteModel(aircraft::AircraftDatabase::Builtin().Find("A320"),
                       test::SimulatedA320Window(2, floor_ft, ceiling_ft), mo);
}

class LogDensityTest : public ::testing::TestWithParam<ModelKind> {};

TEST_P(LogDensityTest, EqualsNegativeCostPlusLogJacobian) {
  const SteModel m = SmallModel(GetParam());
  for (const Cd0Transform cd0_transform : {Cd0Transform::kLog, Cd0Transform::kSoftplus}) {
    SteLogDensity target(m, cd0_transform);
    const Eigen::VectorXd u = target.ToUnconstrained(m.program.initial(), 0.05);
    std::vector<double> x;
    target.ToConstrained(u, &x);
    double cost = 0.0;  // the posterior's terms (all but the MAP-only volume)
    ASSERT_TRUE(m.program.AccumulateTerms(x.data(), PosteriorTerms(m.program), &cost, nullptr));
    // Log-Jacobian written out independently: e (uniform prior) probit
    // log((hi-lo) phi(u)), other intervals log((hi-lo) s (1-s)), C_D0's softplus
    // x = c log(1 + e^u) with c = 5 % of its prior mean log(c / (1 + e^-u)),
    // any other lower bound (and C_D0 under exp) u.
    const bool softplus = cd0_transform == Cd0Transform::kSoftplus;
    double log_jac = 0;
    for (const auto& b : m.program.blocks())
      for (int i = 0; i < b.size; ++i) {
        const double ui = u[b.offset + i];
        const bool e = b.name == "polar" && i == 1, cd0 = b.name == "polar" && i == 0;
        if (cd0 && softplus) {
          ASSERT_TRUE(std::isfinite(b.lower[i]) && !std::isfinite(b.upper[i]));
          log_jac += std::log(0.05 * m.options.cd0_prior_mean / (1 + std::exp(-ui)));
        } else if (e) {
          log_jac += std::log((b.upper[i] - b.lower[i]) * std::exp(-0.5 * ui * ui) / std::sqrt(2 * M_PI));
        } else if (std::isfinite(b.lower[i]) && std::isfinite(b.upper[i])) {
          const double s = 1 / (1 + std::exp(-ui));
          log_jac += std::log((b.upper[i] - b.lower[i]) * s * (1 - s));
        } else if (std::isfinite(b.lower[i])) {
          log_jac += ui;
        }
      }
    EXPECT_NEAR(target.Evaluate(u, nullptr), -cost + log_jac, 1e-8 * std::fabs(cost)) << softplus;
  }
}

TEST_P(LogDensityTest, GradientMatchesCentralDifferences) {
  const SteModel m = SmallModel(GetParam());
  for (const Cd0Transform cd0_transform : {Cd0Transform::kLog, Cd0Transform::kSoftplus}) {
    SteLogDensity target(m, cd0_transform);
    const Eigen::VectorXd u = target.ToUnconstrained(m.program.initial(), 0.05);
    const auto r = mcmc::CheckGradient(target, u, 1e-5);
    EXPECT_TRUE(r.ok) << r.message;
  }
}

TEST_P(LogDensityTest, LaplaceWhiteningIsAnExactLinearChangeOfVariables) {
  SteModel m = SmallModel(GetParam());
  fit::MapOptions mo;
  mo.compute_covariance = false;
  const fit::MapResult map = fit::FitMap(m, mo);
  SteLogDensity base(m);
  const Eigen::VectorXd u0 = base.ToUnconstrained(map.x, 0.02);
  LaplacePreconditioned pre(base, u0);
  // Round trip and equal densities (constant Jacobian: differences of log
  // densities between two points agree exactly).
  Eigen::VectorXd z1 = Eigen::VectorXd::Constant(pre.Dimension(), 0.3);
  Eigen::VectorXd z2 = Eigen::VectorXd::Constant(pre.Dimension(), -0.2);
  EXPECT_LT((pre.FromBase(pre.ToBase(z1)) - z1).norm(), 1e-8 * z1.norm());
  // ToBase's triangular solve against FromBase's product with Eigen's factor,
  // on a point with every coordinate different.
  Eigen::VectorXd z3(pre.Dimension());
  for (int i = 0; i < z3.size(); ++i) z3[i] = std::sin(1.0 + 0.7 * i);
  EXPECT_LT((pre.FromBase(pre.ToBase(z3)) - z3).norm(), 1e-8 * z3.norm());
  const double d_pre = pre.Evaluate(z1, nullptr) - pre.Evaluate(z2, nullptr);
  const double d_base = base.Evaluate(pre.ToBase(z1), nullptr) - base.Evaluate(pre.ToBase(z2), nullptr);
  EXPECT_NEAR(d_pre, d_base, 1e-9 * std::max(1.0, std::fabs(d_base)));
  const auto r = mcmc::CheckGradient(pre, z1 * 0.1, 1e-5);
  EXPECT_TRUE(r.ok) << r.message;
  // Near the mode the whitened density is close to a standard normal: the
  // log density drops by about |z|^2 / 2 along a unit direction.
  Eigen::VectorXd dir = Eigen::VectorXd::Zero(pre.Dimension());
  dir[0] = 1.0;
  const double drop = pre.Evaluate(Eigen::VectorXd::Zero(pre.Dimension()), nullptr) - pre.Evaluate(0.5 * dir, nullptr);
  EXPECT_NEAR(drop, 0.125, 0.06);
}

INSTANTIATE_TEST_SUITE_P(Models, LogDensityTest, ::testing::Values(ModelKind::kPaper, ModelKind::kKinematic),
                         [](const auto& info) { return std::string(ToString(info.param)); });

}  // namespace
}  // namespace ste::model

namespace ste::model {
namespace {

// The prior of e is the one residual (e - mean) / sd: the cost of the default
// model (Normal prior) exceeds that of the same model with a flat prior by
// exactly (e - mean)^2 / (2 sd^2) at any point, whatever the other parameters.
TEST(EPrior, NormalPriorAddsExactlyItsQuadraticTerm) {
  for (const ModelKind kind : {ModelKind::kKinematic, ModelKind::kPaper}) {
    const SteModel normal = SmallModel(kind);
    ASSERT_FALSE(normal.options.e_prior_flat());
    ModelOptions o = normal.options;
    o.e_prior_sd = 0.0;
    const SteModel flat = BuildSteModel(normal.aircraft, normal.flights, o);
    std::vector<double> x = normal.program.initial();
    const int e_index = normal.program.block(normal.polar_block).offset + 1;
    for (const double e : {0.62, 0.8, 0.91, 0.99}) {
      x[e_index] = e;
      double cn = 0, cf = 0;
      ASSERT_TRUE(normal.program.Cost(x.data(), &cn));
      ASSERT_TRUE(flat.program.Cost(x.data(), &cf));
      const double z = (e - o.e_prior_mean) / normal.options.e_prior_sd;
      EXPECT_NEAR(cn - cf, 0.5 * z * z, 1e-9 * std::max(1.0, std::fabs(cn))) << e;
    }
  }
}

TEST(PaperDeltaStates, ChangeOfVariablesPreservesTheDensity) {
  // cost_delta(x_z) + sum_t (log qS_t - log m_t) must equal cost_paper(x) when
  // z_t = Delta C_D_t / sigma_cd at x: the z prior is the Delta C_D likelihood,
  // the acceleration prior is evaluated at a(z) = a, and the log term is
  // -log|da/dz| up to the constant log sigma_cd.
  SteModel paper = SmallModel(ModelKind::kPaper);
  ModelOptions o = paper.options;
  o.paper_delta_states = true;
  const SteModel delta = BuildSteModel(paper.aircraft, paper.flights, o);
  std::vector<double> x = paper.program.initial();
  // Move off the observations so that every term is non-trivial.
  x[paper.program.block(paper.polar_block).offset] = 0.03;
  for (size_t i = paper.program.block(paper.polar_block).offset + 2; i < x.size(); ++i) x[i] *= 1.0 + 1e-3;
  std::vector<double> xz = x;
  double log_jac_sum = 0;
  for (size_t f = 0; f < paper.flights.size(); ++f) {
    const auto steps = paper.Steps(x.data(), static_cast<int>(f));
    for (size_t t = 0; t < steps.size(); ++t) {
      xz[delta.program.block(delta.layout[f].state_blocks[t]).offset + 1] = steps[t].delta_cd / o.sigma_cd;
      // q S from the states, written out: p(h) / (R tau) * V^2 / 2 * S.
      const double* s = x.data() + paper.program.block(paper.layout[f].state_blocks[t]).offset;
      const double p = physics::IsaAtmosphere::Pressure(s[4]);
      const double qs = 0.5 * p / (physics::kGasConstantAir * s[3]) * s[0] * s[0] * paper.aircraft.wing_area_m2;
      log_jac_sum += std::log(qs) - std::log(steps[t].mass_kg);
    }
  }
  double c_paper, c_delta;
  ASSERT_TRUE(paper.program.Cost(x.data(), &c_paper));
  ASSERT_TRUE(delta.program.Cost(xz.data(), &c_delta));
  EXPECT_NEAR(c_delta + log_jac_sum, c_paper, 1e-7 * std::fabs(c_paper));
  // And the sampler's gradient of the delta program is right.
  SteLogDensity target(delta);
  const auto r = mcmc::CheckGradient(target, target.ToUnconstrained(xz, 0.05), 1e-5);
  EXPECT_TRUE(r.ok) << r.message;
}

}  // namespace
}  // namespace ste::model

namespace ste::model {
namespace {

// The shear along e is a change of variables with unit Jacobian: the sheared
// target at u equals the plain target at ToPlain(u), the gradient is right, and
// ToUnconstrained / ToConstrained are inverse to each other through it.
TEST(ShearAlongE, LeavesTheDensityUnchangedAndItsGradientRight) {
  // The whole 3,000-10,000 ft climb: in a short window the masses hardly follow e.
  SteModel m = SmallModel(ModelKind::kKinematic, 3000, 10000);
  fit::MapOptions mo;
  mo.compute_covariance = false;
  const fit::MapResult map = fit::FitMap(m, mo);
  const std::vector<double> centre = fit::WhiteningCentre(m, map.x);  // e off its bound
  SteLogDensity plain(m), sheared(m);
  fit::SetShearAlongE(m, centre, &sheared);
  ASSERT_TRUE(sheared.sheared());
  const Eigen::VectorXd u0 = sheared.ToUnconstrained(centre, 1e-9);
  std::vector<double> x;
  sheared.ToConstrained(u0, &x);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], centre[i], 1e-8 * std::max(1.0, std::fabs(centre[i]))) << i;
  for (double de : {-2.5, -0.4, 0.0, 1.1, 3.7}) {  // inside and beyond the knots
    Eigen::VectorXd u = u0;
    u[sheared.e_index()] += de;
    u[sheared.cd0_index()] += 0.01;
    const Eigen::VectorXd w = sheared.ToPlain(u);
    EXPECT_NEAR(w[sheared.e_index()], u[sheared.e_index()], 0.0);
    EXPECT_NEAR(sheared.Evaluate(u, nullptr), plain.Evaluate(w, nullptr), 1e-10 * std::fabs(plain.Evaluate(w, nullptr)));
    const auto r = mcmc::CheckGradient(sheared, u, 1e-5);
    EXPECT_TRUE(r.ok) << de << ": " << r.message;
  }
  // The shear follows the conditional mode: at e's probit coordinate 1 the
  // sheared coordinates of the conditional mode equal those of the centre's
  // conditional mode at coordinate 0 (both lie on the path), up to the solves.
  std::vector<double> at0, at1;
  const mcmc::Bijection& te = sheared.transform(sheared.e_index());
  ASSERT_TRUE(fit::ConditionalModeAtE(m, centre, te.Value(0.0), &at0));
  ASSERT_TRUE(fit::ConditionalModeAtE(m, at0, te.Value(1.0), &at1));
  const Eigen::VectorXd v0 = sheared.ToUnconstrained(at0, 1e-9), v1 = sheared.ToUnconstrained(at1, 1e-9);
  const Eigen::VectorXd p0 = plain.ToUnconstrained(at0, 1e-9), p1 = plain.ToUnconstrained(at1, 1e-9);
  // The mass moves along e in plain coordinates, hardly in sheared ones (the
  // solves stop at Ceres' default tolerances); log C_D0 barely moves at all in
  // this short window, and stays put in sheared coordinates too.
  const int mass = m.program.block(m.layout[0].mass_block).offset;
  EXPECT_GT(std::fabs(p1[mass] - p0[mass]), 0.01);
  EXPECT_LT(std::fabs(v1[mass] - v0[mass]), 0.1 * std::fabs(p1[mass] - p0[mass]));
  EXPECT_LT(std::fabs(v1[sheared.cd0_index()] - v0[sheared.cd0_index()]), 0.01);
}

// ConditionalModeAtE holds e exactly and moves everything else to where the
// cost is stationary in them.
TEST(ConditionalModeAtE, HoldsEAndIsStationaryInTheRest) {
  SteModel m = SmallModel(ModelKind::kKinematic);
  fit::MapOptions mo;
  mo.compute_covariance = false;
  const fit::MapResult map = fit::FitMap(m, mo);
  const int e_at = m.program.block(m.polar_block).offset + 1;
  const double e = m.Oswald(map.x.data()) > 0.92 ? 0.87 : 0.97;
  std::vector<double> x;
  ASSERT_TRUE(fit::ConditionalModeAtE(m, map.x, e, &x));
  EXPECT_EQ(x[e_at], e);
  const int mass = m.program.block(m.layout[0].mass_block).offset;
  EXPECT_GT(std::fabs(x[mass] - map.x[mass]), 1.0) << "the mass follows e";
  double cost;
  std::vector<double> g(x.size());
  ASSERT_TRUE(m.program.CostAndGradient(x.data(), &cost, g.data()));
  std::vector<double> g_map(x.size());
  double c_map;
  std::vector<double> x_e = map.x;
  x_e[e_at] = e;  // the start, with e moved: not stationary
  ASSERT_TRUE(m.program.CostAndGradient(x_e.data(), &c_map, g_map.data()));
  EXPECT_LT(cost, c_map);
  for (int i : {e_at - 1, mass}) EXPECT_LT(std::fabs(g[i]), 1e-3 * std::max(1.0, std::fabs(g_map[i]))) << i;
}

}  // namespace
}  // namespace ste::model
