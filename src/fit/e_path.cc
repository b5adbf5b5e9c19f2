// The posterior along e; see include/ste/fit/e_path.h.
#include "ste/fit/e_path.h"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "ste/fit/map_fit.h"
#include "ste/model/laplace_preconditioner.h"

namespace ste::fit {

bool Cd0OnItsBound(const model::SteModel& m, double cd0) { return cd0 < 0.01 * m.options.cd0_prior_mean; }

bool ConditionalModeAtE(const model::SteModel& m, const std::vector<double>& x, double e_value,
                        std::vector<double>* out) {
  model::SteModel c = m;
  const int e_at = c.program.block(c.polar_block).offset + 1;
  c.program.mutable_initial() = x;
  c.program.mutable_initial()[e_at] = e_value;
  c.program.SetElementConstant(c.polar_block, 1);
  MapOptions o;
  o.global_start = GlobalStart::kNever;
  o.compute_covariance = false;
  MapResult r = FitMap(c, o);
  if (r.x.size() != x.size()) return false;
  for (double v : r.x)
    if (!std::isfinite(v)) return false;
  r.x[e_at] = e_value;
  *out = std::move(r.x);
  return true;
}

namespace {

// Which blocks are local to a step (the latent states, per-step masses);
// every other block holds global parameters (C_D0, e, masses, effects).
std::vector<bool> StepLocalBlocks(const model::SteModel& m) {
  std::vector<bool> local(m.program.blocks().size(), false);
  for (const model::FlightLayout& l : m.layout) {
    for (int b : l.state_blocks) local[b] = true;
    for (int b : l.step_mass_blocks) local[b] = true;
  }
  return local;
}

// Whether a global parameter other than e (C_D0, a mass, an effect parameter)
// sits on a bound at x: C_D0 below 1 % of its prior mean, anything else within
// 1e-4 of its range of a bound. There the unconstrained image is far out in a
// flat tail (C_D0 = 1e-9 is u = -21 under exp, -14 under the softplus) and its
// curvature says nothing about the posterior, so neither the whitening nor the
// shear may be built on such a point.
bool GlobalOnABound(const model::SteModel& m, const std::vector<double>& x) {
  if (Cd0OnItsBound(m, m.Cd0(x.data()))) return true;
  const std::vector<bool> local = StepLocalBlocks(m);
  for (size_t b = 0; b < m.program.blocks().size(); ++b) {
    if (local[b] || static_cast<int>(b) == m.polar_block) continue;
    const model::ParameterBlock& blk = m.program.block(static_cast<int>(b));
    for (int i = 0; i < blk.size; ++i) {
      const double lo = blk.lower[i], hi = blk.upper[i], v = x[blk.offset + i];
      if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
      const double w = 1e-4 * (hi - lo);
      if (v < lo + w || v > hi - w) return true;
    }
  }
  return false;
}

}  // namespace

// Where the profile along e starts, and the whitening's centre where the
// profile is incomplete (MarginalModeAlongE otherwise). e is prior-dominated and the MAP
// often lies on a bound of its prior, where the Gauss-Newton curvature of the
// unconstrained e describes the posterior's bulk badly (the chains then adapt
// smaller steps, need more leapfrogs per draw and mix e slowly). Within 5 % of
// a bound, the centre is the conditional mode with e at its prior's midpoint
// instead, unless that puts another global parameter on a bound (GlobalOnABound).
std::vector<double> WhiteningCentre(const model::SteModel& m, const std::vector<double>& x_map) {
  if (m.options.kind != model::ModelKind::kKinematic) return x_map;
  const double lo = m.options.e_min, hi = m.options.e_max, e = m.Oswald(x_map.data());
  if (std::min(e - lo, hi - e) > 0.05 * (hi - lo)) return x_map;
  std::vector<double> x;
  return ConditionalModeAtE(m, x_map, 0.5 * (lo + hi), &x) && !GlobalOnABound(m, x) ? x : x_map;
}

namespace {

// Every unconstrained coordinate of a global parameter but e: C_D0, the flight
// masses, the effect parameters. The latent states are left out of the shear:
// their paths move by fractions of their sd, and the solver's round-off in
// 2 x steps paths costs more than it gains (it leaves many whitened Hessian
// eigenvalues off 1 where the shear of the globals alone leaves a few).
std::vector<int> ShearedParameters(const model::SteModel& m, int e_at) {
  const std::vector<bool> local = StepLocalBlocks(m);
  std::vector<int> params;
  for (size_t b = 0; b < m.program.blocks().size(); ++b) {
    if (local[b]) continue;
    const model::ParameterBlock& blk = m.program.block(static_cast<int>(b));
    for (int i = 0; i < blk.size; ++i)
      if (blk.offset + i != e_at) params.push_back(blk.offset + i);
  }
  return params;
}

// The Laplace log marginal of u_e at u: log q(u) - 1/2 log det H + 1/2 g^T H^-1 g,
// with H the Gauss-Newton Hessian of -log q and g the gradient of log q, both
// in every coordinate but e_at (its row and column replaced by a unit
// diagonal). The gradient term is the quadratic expansion's rise from u to its
// maximum: the knots are modes of the MAP objective, whose volume term
// (ResidualTerm::kMapOnly) the sampled density leaves out. NaN if log q is not
// finite or H not positive definite.
double LaplaceLogMarginal(const model::SteLogDensity& target, const Eigen::VectorXd& u, int e_at) {
  Eigen::VectorXd g(u.size());
  const double lq = target.Evaluate(u, &g);
  if (!std::isfinite(lq) || !g.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  g[e_at] = 0.0;
  Eigen::SparseMatrix<double> h = model::GaussNewtonHessian(target, u, 0.0);
  h.prune([e_at](Eigen::Index r, Eigen::Index c, double) { return r != e_at && c != e_at; });
  h.coeffRef(e_at, e_at) = 1.0;
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(h.selfadjointView<Eigen::Lower>());
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::SparseMatrix<double> l = llt.matrixL();
  const double half_log_det = l.diagonal().array().log().sum();
  return lq - half_log_det + 0.5 * g.dot(llt.solve(g));
}

}  // namespace

EProfile ProfileAlongE(const model::SteModel& m, const std::vector<double>& centre,
                       const model::SteLogDensity& target) {
  EProfile p;
  if (m.options.kind != model::ModelKind::kKinematic) return p;
  for (int k = -3; k <= 3; ++k) p.knots.push_back(k);
  const int n = static_cast<int>(p.knots.size()), mid = 3;
  const int e_at = target.e_index();
  const mcmc::Bijection& te = target.transform(e_at);
  p.modes.assign(n, {});
  p.log_marginal.assign(n, std::numeric_limits<double>::quiet_NaN());
  // From the centre outwards in both directions, each solve warm-started.
  for (int dir : {-1, 1}) {
    std::vector<double> x = centre;
    for (int k = dir < 0 ? mid : mid + 1; k >= 0 && k < n; k += dir) {
      std::vector<double> xk;
      if (!ConditionalModeAtE(m, x, te.Value(p.knots[k]), &xk) || GlobalOnABound(m, xk)) return p;
      p.log_marginal[k] = LaplaceLogMarginal(target, target.ToUnconstrained(xk, 1e-9), e_at);
      p.modes[k] = xk;
      x = std::move(xk);
    }
  }
  p.complete = true;
  return p;
}

void SetShearAlongE(const model::SteModel& m, const EProfile& profile, model::SteLogDensity* target) {
  if (!profile.complete) return;
  const int e_at = target->e_index();
  const std::vector<int> params = ShearedParameters(m, e_at);
  std::vector<std::vector<double>> shifts(params.size(), std::vector<double>(profile.knots.size()));
  for (size_t k = 0; k < profile.knots.size(); ++k) {
    const Eigen::VectorXd u = target->ToPlain(target->ToUnconstrained(profile.modes[k], 1e-9));
    for (size_t j = 0; j < params.size(); ++j) shifts[j][k] = u[params[j]];
  }
  target->SetShearAlongE(params, profile.knots, shifts);
}

void SetShearAlongE(const model::SteModel& m, const std::vector<double>& centre, model::SteLogDensity* target) {
  SetShearAlongE(m, ProfileAlongE(m, centre, *target), target);
}

bool MarginalModeAlongE(const model::SteModel& m, const EProfile& profile, const model::SteLogDensity& target,
                        std::vector<double>* x) {
  if (!profile.complete) return false;
  const std::vector<double>& y = profile.log_marginal;
  const int n = static_cast<int>(y.size());
  int best = -1;
  for (int k = 0; k < n; ++k)
    if (std::isfinite(y[k]) && (best < 0 || y[k] > y[best])) best = k;
  if (best < 0) return false;
  double u = profile.knots[best];
  if (best > 0 && best + 1 < n && std::isfinite(y[best - 1]) && std::isfinite(y[best + 1])) {
    // Knots one apart; y[best] is the largest, so the curvature is <= 0 and
    // the vertex lies within half a knot of the best one.
    const double curvature = y[best - 1] - 2.0 * y[best] + y[best + 1];
    if (curvature < 0.0) u += 0.5 * (y[best - 1] - y[best + 1]) / curvature;
  }
  std::vector<double> at;
  if (!ConditionalModeAtE(m, profile.modes[best], target.transform(target.e_index()).Value(u), &at) ||
      GlobalOnABound(m, at))
    return false;
  *x = std::move(at);
  return true;
}

}  // namespace ste::fit
