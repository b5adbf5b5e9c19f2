// A linear change of variables that whitens the posterior at its mode:
//   u = u0 + P^T L^{-T} z,   H = P^T L L^T P,
// where H is the Gauss-Newton Hessian of the negative log density in
// unconstrained space at u0 (sparse, from the same cost functions) and P the
// fill-reducing permutation of its Cholesky factor. The Jacobian is constant,
// so the posterior of z is the posterior of u, exactly, up to a constant; near
// the mode z is close to N(0, I), which a diagonal NUTS metric handles well.
//
// Why: the latent trajectory of the kinematic model (and the per-step states
// of the paper's model) are tied to their neighbours and to the polar and mass
// through banded, strongly correlated terms; no diagonal metric can follow
// them (the trees grow to hundreds of leapfrogs per draw). Sparse Cholesky of
// the banded-plus-arrow Hessian costs O(steps).
//
//   model::SteLogDensity base(model);
//   model::LaplacePreconditioned target(base, u0);
//   auto r = mcmc::RunChains(target, Eigen::VectorXd::Zero(target.Dimension()), opts, {}, nullptr);
//   Eigen::VectorXd u = target.ToBase(r.chains[0].draws.row(0).transpose());
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <vector>

#include "ste/model/log_density.h"

namespace ste::model {

// Gauss-Newton Hessian J_u^T J_u of the cost at u (plus the curvature of the
// interval transforms' log-Jacobians), with `ridge` added to the diagonal.
Eigen::SparseMatrix<double> GaussNewtonHessian(const SteLogDensity& base, const Eigen::VectorXd& u, double ridge);

class LaplacePreconditioned : public mcmc::LogDensity {
 public:
  // @throw std::runtime_error if the Hessian cannot be factorised even with a ridge.
  LaplacePreconditioned(const SteLogDensity& base, const Eigen::VectorXd& u0);

  int Dimension() const override { return base_.Dimension(); }
  double Evaluate(const Eigen::VectorXd& z, Eigen::VectorXd* grad) const override;
  std::vector<std::string> ParameterNames() const override;

  Eigen::VectorXd ToBase(const Eigen::VectorXd& z) const;    // z -> u
  Eigen::VectorXd FromBase(const Eigen::VectorXd& u) const;  // u -> z
  double ridge() const { return ridge_; }

 private:
  // The factor's strictly lower part by columns and its inverse diagonal, for
  // the two triangular solves of every gradient (a sixth of the sampler's time
  // through Eigen's generic solve, whose backward dot products are one serial
  // chain of multiply-adds).
  struct Factor {
    std::vector<int> start, row;
    std::vector<double> value, inv_diag;
  };
  // From a lower-triangular factor (compressed, rows sorted per column).
  static Factor ColumnsOf(const Eigen::SparseMatrix<double>& l);
  void SolveLower(Eigen::VectorXd* b) const;       // b <- L^{-1} b
  void SolveLowerAdjoint(Eigen::VectorXd* b) const;  // b <- L^{-T} b

  const SteLogDensity& base_;
  Eigen::VectorXd u0_;
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt_;
  Factor factor_;
  double ridge_ = 0;
};

}  // namespace ste::model
