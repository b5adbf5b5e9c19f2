// The sampler's log density is the negative Ceres cost plus the transforms'
// log-Jacobians, its gradient matches central differences, and the
// Laplace-whitened coordinates are an exact linear change of variables.
#include "ste/model/log_density.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ste/fit/map_fit.h"
#include "ste/mcmc/gradient_check.h"
#include "ste/model/laplace_preconditioner.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"

namespace ste::model {
namespace {

SteModel SmallModel(ModelKind kind) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  sim::FleetOptions fo;
  fo.typecode = "A320";
  fo.n_flights = 2;
  fo.seed = 3;
  fo.cd0 = 0.022;
  fo.oswald_e = 0.9;
  std::vector<trajectory::FlightSeries> flights;
  for (const auto& f : sim::SimulateFleet(ac, fo)) {
    trajectory::PreprocessOptions po;
    po.climb_floor_ft = 6000;  // a short window keeps the test small
    po.climb_ceiling_ft = 7000;
    flights.push_back(trajectory::Preprocess(f.observed, po));
  }
  ModelOptions mo;
  mo.SetKind(kind);
  return BuildSteModel(ac, flights, mo);
}

class LogDensityTest : public ::testing::TestWithParam<ModelKind> {};

TEST_P(LogDensityTest, EqualsNegativeCostPlusLogJacobian) {
  const SteModel m = SmallModel(GetParam());
  SteLogDensity target(m);
  const Eigen::VectorXd u = target.ToUnconstrained(m.program.initial(), 0.05);
  std::vector<double> x;
  target.ToConstrained(u, &x);
  double cost = 0.0;  // the posterior's terms (all but the MAP-only volume)
  ASSERT_TRUE(m.program.AccumulateTerms(x.data(), PosteriorTerms(m.program), &cost, nullptr));
  // Log-Jacobian written out independently: interval log((hi-lo) s (1-s)), lower bound u.
  double log_jac = 0;
  for (const auto& b : m.program.blocks())
    for (int i = 0; i < b.size; ++i) {
      const double ui = u[b.offset + i];
      if (std::isfinite(b.lower[i]) && std::isfinite(b.upper[i])) {
        const double s = 1 / (1 + std::exp(-ui));
        log_jac += std::log((b.upper[i] - b.lower[i]) * s * (1 - s));
      } else if (std::isfinite(b.lower[i])) {
        log_jac += ui;
      }
    }
  EXPECT_NEAR(target.Evaluate(u, nullptr), -cost + log_jac, 1e-8 * std::fabs(cost));
}

TEST_P(LogDensityTest, GradientMatchesCentralDifferences) {
  const SteModel m = SmallModel(GetParam());
  SteLogDensity target(m);
  const Eigen::VectorXd u = target.ToUnconstrained(m.program.initial(), 0.05);
  const auto r = mcmc::CheckGradient(target, u, 1e-5);
  EXPECT_TRUE(r.ok) << r.message;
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
