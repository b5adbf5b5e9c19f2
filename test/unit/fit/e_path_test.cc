// e's Laplace marginal along its conditional modes (fit/e_path.h): each knot's
// value is the sampler's log density minus half the log-determinant of the
// other coordinates' curvature plus the quadratic rise to their mode, written
// out here with a dense factorisation,
// and the marginal's mode is the vertex of the parabola through the best knots.
#include "ste/fit/e_path.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>

#include "ste/fit/map_fit.h"
#include "ste/model/laplace_preconditioner.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"
#include "sim_util.h"

namespace ste::fit {
namespace {

// Two short simulated A320 climbs (6,000-7,000 ft): a few hundred coordinates,
// small enough for a dense Hessian.
model::SteModel ShortClimbs() {
  return model::BuildSteModel(aircraft::AircraftDatabase::Builtin().Find("A320"),
                              test::SimulatedA320Window(2, 6000, 7000), model::ModelOptions{});
}

struct Fixture {
  model::SteModel m = ShortClimbs();
  std::vector<double> centre;
  Fixture() {
    MapOptions mo;
    mo.compute_covariance = false;
    centre = WhiteningCentre(m, FitMap(m, mo).x);
  }
};

TEST(EProfile, LogMarginalIsTheLaplaceApproximationInTheOthers) {
  Fixture f;
  const model::SteLogDensity target(f.m);
  const EProfile p = ProfileAlongE(f.m, f.centre, target);
  ASSERT_TRUE(p.complete);
  ASSERT_EQ(p.knots.size(), 7u);
  const int e_at = target.e_index();
  const mcmc::Bijection& te = target.transform(e_at);
  for (size_t k = 0; k < p.knots.size(); ++k) {
    EXPECT_EQ(p.knots[k], static_cast<double>(k) - 3.0);
    ASSERT_EQ(p.modes[k].size(), f.centre.size());
    EXPECT_EQ(p.modes[k][e_at], te.Value(p.knots[k])) << "the knot holds e";
    const Eigen::VectorXd u = target.ToUnconstrained(p.modes[k], 1e-9);
    // Dense: the Hessian without e's row and column.
    const Eigen::MatrixXd h = Eigen::MatrixXd(model::GaussNewtonHessian(target, u, 0.0)).selfadjointView<Eigen::Lower>();
    const int n = static_cast<int>(h.rows());
    std::vector<int> keep;
    for (int i = 0; i < n; ++i)
      if (i != e_at) keep.push_back(i);
    Eigen::MatrixXd others(n - 1, n - 1);
    for (int i = 0; i < n - 1; ++i)
      for (int j = 0; j < n - 1; ++j) others(i, j) = h(keep[i], keep[j]);
    const Eigen::LLT<Eigen::MatrixXd> llt(others);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const double half_log_det = Eigen::MatrixXd(llt.matrixL()).diagonal().array().log().sum();
    Eigen::VectorXd g(n);
    const double lq = target.Evaluate(u, &g);
    Eigen::VectorXd g_others(n - 1);
    for (int i = 0; i < n - 1; ++i) g_others[i] = g[keep[i]];
    const double rise = 0.5 * g_others.dot(llt.solve(g_others));
    EXPECT_GE(rise, 0.0);
    const double expected = lq - half_log_det + rise;
    EXPECT_NEAR(p.log_marginal[k], expected, 1e-8 * std::fabs(expected)) << "knot " << p.knots[k];
  }
}

TEST(MarginalModeAlongE, ConditionalModeAtTheParabolasVertex) {
  Fixture f;
  const model::SteLogDensity target(f.m);
  EProfile p = ProfileAlongE(f.m, f.centre, target);
  ASSERT_TRUE(p.complete);
  const int e_at = target.e_index();
  const mcmc::Bijection& te = target.transform(e_at);
  // A parabola with its vertex at u_e = 0.3 between the knots 0 and 1.
  for (size_t k = 0; k < p.knots.size(); ++k) p.log_marginal[k] = -2.0 * (p.knots[k] - 0.3) * (p.knots[k] - 0.3);
  std::vector<double> x;
  ASSERT_TRUE(MarginalModeAlongE(f.m, p, target, &x));
  EXPECT_NEAR(te.Inverse(x[e_at]), 0.3, 1e-12);
  std::vector<double> direct;
  ASSERT_TRUE(ConditionalModeAtE(f.m, p.modes[3], te.Value(0.3), &direct));
  ASSERT_EQ(x.size(), direct.size());
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], direct[i], 1e-9 * std::max(1.0, std::fabs(direct[i]))) << i;
  // Rising to the end of the profile: the last knot, not an extrapolation.
  for (size_t k = 0; k < p.knots.size(); ++k) p.log_marginal[k] = p.knots[k];
  ASSERT_TRUE(MarginalModeAlongE(f.m, p, target, &x));
  EXPECT_NEAR(te.Inverse(x[e_at]), 3.0, 1e-9);
  // Nothing to go on.
  p.log_marginal.assign(p.knots.size(), std::nan(""));
  std::vector<double> untouched = {1.0};
  EXPECT_FALSE(MarginalModeAlongE(f.m, p, target, &untouched));
  p.complete = false;
  EXPECT_FALSE(MarginalModeAlongE(f.m, p, target, &untouched));
  EXPECT_EQ(untouched, std::vector<double>{1.0});
}

// The paper's model has no profile: its e is not sheared or re-centred.
TEST(EProfile, NoneForThePapersModel) {
  model::SteModel m = ShortClimbs();
  model::ModelOptions o;
  o.SetKind(model::ModelKind::kPaper);
  m = model::BuildSteModel(m.aircraft, m.flights, o);
  const model::SteLogDensity target(m);
  const EProfile p = ProfileAlongE(m, m.program.initial(), target);
  EXPECT_FALSE(p.complete);
  EXPECT_TRUE(p.knots.empty());
}

}  // namespace
}  // namespace ste::fit
