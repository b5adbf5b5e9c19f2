// The trajectory prior's log normaliser: its log-determinant against a dense
// Hessian built from finite-difference Jacobians, the table against direct
// values, the cost's derivative against central differences, and where the
// model adds it.
#include "ste/model/state_prior_normaliser.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "ste/aircraft/aircraft_db.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"

namespace ste::model {
namespace {

SteModel OneFlight(ModelKind kind = ModelKind::kKinematic, bool normaliser = true) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  sim::FleetOptions fo;
  fo.typecode = "A320";
  fo.n_flights = 1;
  fo.seed = 5;
  fo.cd0 = 0.022;
  fo.oswald_e = 0.9;
  trajectory::PreprocessOptions po;
  po.climb_floor_ft = 6000;  // short: the dense reference stays small
  po.climb_ceiling_ft = 7000;
  std::vector<trajectory::FlightSeries> flights;
  for (const auto& f : sim::SimulateFleet(ac, fo)) flights.push_back(trajectory::Preprocess(f.observed, po));
  ModelOptions mo;
  mo.SetKind(kind);
  mo.state_prior_normaliser = normaliser;
  return BuildSteModel(ac, flights, mo);
}

// 1/2 log det (J^T J + 1e-6 I) with J from central differences of the
// whitened residuals, factorised densely.
double DenseLogDet(const SteModel& m, double mass, bool observations) {
  const ModelProgram& p = m.program;
  std::vector<double> x = p.initial();
  x[p.block(m.layout[0].mass_block).offset] = mass;
  std::vector<int> cols;
  for (int b : m.layout[0].state_blocks) cols.push_back(p.block(b).offset), cols.push_back(p.block(b).offset + 1);
  std::vector<int> terms;
  for (size_t k = 0; k < p.terms().size(); ++k) {
    const auto kind = p.terms()[k].kind;
    if (kind == ResidualTerm::kSmoothness || kind == ResidualTerm::kDragCoefficient ||
        (observations && kind == ResidualTerm::kObservation))
      terms.push_back(static_cast<int>(k));
  }
  int rows = 0;
  for (int k : terms) rows += p.terms()[k].cost->num_residuals();
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(rows, cols.size());
  std::vector<double> rp(p.max_residuals_per_term()), rm(p.max_residuals_per_term());
  for (size_t c = 0; c < cols.size(); ++c) {
    const double h = (c % 2 == 0 ? 1e-3 : 1e-4);  // m, m/s
    int row = 0;
    for (int k : terms) {
      const int nr = p.terms()[k].cost->num_residuals();
      std::vector<double> xp = x, xm = x;
      xp[cols[c]] += h;
      xm[cols[c]] -= h;
      EXPECT_TRUE(p.TermResiduals(k, xp.data(), rp.data()));
      EXPECT_TRUE(p.TermResiduals(k, xm.data(), rm.data()));
      for (int i = 0; i < nr; ++i) jac(row + i, c) = (rp[i] - rm[i]) / (2 * h);
      row += nr;
    }
  }
  Eigen::MatrixXd hess = jac.transpose() * jac;
  hess.diagonal().array() += 1e-6;
  const Eigen::LLT<Eigen::MatrixXd> llt(hess);
  EXPECT_EQ(llt.info(), Eigen::Success);
  return llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
}

TEST(StatePriorNormaliser, LogDetEqualsDenseFiniteDifferenceHessian) {
  const SteModel m = OneFlight();
  for (double mass : {50000.0, 65000.0, 76000.0})
    for (auto which : {StateHessian::kPriorOnly, StateHessian::kWithObservations}) {
      SCOPED_TRACE(mass);
      const double ref = DenseLogDet(m, mass, which == StateHessian::kWithObservations);
      // Central differences are exact to ~1e-8 relative on these smooth residuals.
      EXPECT_NEAR(StateLogDet(m, 0, mass, which), ref, 1e-6 * std::fabs(ref) + 1e-6);
    }
}

TEST(StatePriorNormaliser, MassShareOfTheLogDetIsBoundedByTheDragSteps) {
  // Each Delta C_D residual scales with m: a direction its term dominates adds
  // d(1/2 log det)/d log m = 1, one the smoothness dominates adds 0. So the
  // slope lies strictly between 0 and the number of drag steps, and adding
  // the (mass-independent) observation precision can only lower it.
  const SteModel m = OneFlight();
  const double m1 = 60000, m2 = 66000;
  const auto slope = [&](StateHessian w) {
    return (StateLogDet(m, 0, m2, w) - StateLogDet(m, 0, m1, w)) / std::log(m2 / m1);
  };
  int drag_steps = 0;
  for (int d : m.layout[0].drag_terms) drag_steps += d >= 0;
  const double prior = slope(StateHessian::kPriorOnly), post = slope(StateHessian::kWithObservations);
  EXPECT_GT(prior, 0.05 * drag_steps);
  EXPECT_LT(prior, drag_steps);
  EXPECT_GT(post, 0.0);
  EXPECT_LT(post, prior);
}

TEST(StatePriorNormaliser, TableInterpolatesTheDirectValue) {
  const SteModel m = OneFlight();
  const auto prior = aircraft::AircraftDatabase::Builtin().Find("A320").mass_prior();
  const auto tables = TabulateStateLogDets(m, 0, prior.lower_kg, prior.upper_kg);
  const LogNormaliserTable& t = tables[0];
  ASSERT_EQ(t.phi.size(), 9u);
  for (size_t i = 0; i < t.phi.size(); ++i)  // the grid holds the direct values, both kinds
    EXPECT_NEAR(tables[1].phi[i],
                StateLogDet(m, 0, std::exp(t.log_m0 + i * t.dlog), StateHessian::kWithObservations), 1e-9);
  const double range = t.phi.back() - t.phi.front();
  for (double f : {0.13, 0.5, 0.77}) {
    const double mass = prior.lower_kg + f * (prior.upper_kg - prior.lower_kg);
    double d = 0;
    const double v = t.Value(mass, &d);
    EXPECT_NEAR(v, StateLogDet(m, 0, mass, StateHessian::kPriorOnly), 1e-3 * std::fabs(range));
    const double h = 50.0;
    const double fd = (StateLogDet(m, 0, mass + h, StateHessian::kPriorOnly) -
                       StateLogDet(m, 0, mass - h, StateHessian::kPriorOnly)) / (2 * h);
    EXPECT_NEAR(d, fd, 0.01 * std::fabs(fd));
  }
}

TEST(StatePriorNormaliser, CostDerivativeMatchesCentralDifferences) {
  const SteModel m = OneFlight();
  const LogNormaliserTable t = TabulateStateLogDets(m, 0, 45000, 78000)[0];
  for (int sign : {-1, +1}) {
    MassLogDetCost cost(t, sign);
    for (double mass : {47000.0, 61234.0, 77000.0}) {
      double r, j, rp, rm;
      const double* p[] = {&mass};
      double* jp[] = {&j};
      ASSERT_TRUE(cost.Evaluate(p, &r, jp));
      const double h = 1.0, mp = mass + h, mm = mass - h;
      const double* pp[] = {&mp};
      const double* pm[] = {&mm};
      ASSERT_TRUE(cost.Evaluate(pp, &rp, nullptr));
      ASSERT_TRUE(cost.Evaluate(pm, &rm, nullptr));
      EXPECT_NEAR(j, (rp - rm) / (2 * h), 1e-6 * std::fabs(j) + 1e-12);
      // 0.5 r^2 - sign phi(m) is the same constant at every mass.
      EXPECT_NEAR(0.5 * rp * rp - sign * t.Value(mp), 0.5 * r * r - sign * t.Value(mass), 1e-8 * (1 + 0.5 * r * r));
    }
  }
}

TEST(StatePriorNormaliser, KinematicModelAddsNormaliserAndMapOnlyVolumePerFlight) {
  const auto count = [](const SteModel& m, ResidualTerm::Kind kind) {
    int n = 0;
    for (const auto& t : m.program.terms())
      n += t.kind == kind && dynamic_cast<const MassLogDetCost*>(t.cost.get()) != nullptr;
    return n;
  };
  const SteModel kin = OneFlight();
  EXPECT_EQ(count(kin, ResidualTerm::kPrior), 1);
  EXPECT_EQ(count(kin, ResidualTerm::kMapOnly), 1);
  EXPECT_EQ(PosteriorTerms(kin.program).size(), kin.program.terms().size() - 1);
  const SteModel off = OneFlight(ModelKind::kKinematic, false);
  EXPECT_EQ(count(off, ResidualTerm::kPrior) + count(off, ResidualTerm::kMapOnly), 0);
  const SteModel paper = OneFlight(ModelKind::kPaper);  // faithful to the paper: no normaliser
  EXPECT_EQ(count(paper, ResidualTerm::kPrior) + count(paper, ResidualTerm::kMapOnly), 0);
}

}  // namespace
}  // namespace ste::model
