#include "ste/model/laplace_preconditioner.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace ste::model {

Eigen::SparseMatrix<double> GaussNewtonHessian(const SteLogDensity& base, const Eigen::VectorXd& u_in, double ridge) {
  const SteModel& m = base.model();
  // In the plain coordinates; the shear's Jacobian A is applied at the end.
  const Eigen::VectorXd u = base.ToPlain(u_in);
  const ModelProgram& prog = m.program;
  const int n = prog.num_parameters();
  std::vector<double> x;
  base.ToConstrained(u, &x);
  // dx/du per parameter, and the transforms' log-Jacobian curvature.
  Eigen::VectorXd dxdu(n), jac_curv(n);
  for (int k = 0; k < n; ++k) {
    dxdu[k] = base.transform(k).DxDu(u[k]);
    jac_curv[k] = base.transform(k).NegLogJacobianCurvature(u[k]);
  }
  // Accumulate J^T J term by term from the cost functions' block Jacobians.
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<double> r(prog.max_residuals_per_term());
  const size_t max_blocks = static_cast<size_t>(prog.max_blocks_per_term());
  std::vector<std::vector<double>> jac(max_blocks);
  std::vector<const double*> params(max_blocks);
  std::vector<double*> jptr(max_blocks);
  for (const ResidualTerm& t : prog.terms()) {
    if (t.kind == ResidualTerm::kLogTerm) continue;  // not a square: no Gauss-Newton curvature
    if (t.kind == ResidualTerm::kMapOnly) continue;  // not part of the density sampled
    const int nr = t.cost->num_residuals();
    const int nb = static_cast<int>(t.blocks.size());
    for (int i = 0; i < nb; ++i) {
      const ParameterBlock& b = prog.block(t.blocks[i]);
      params[i] = x.data() + b.offset;
      jac[i].resize(static_cast<size_t>(nr) * b.size);
      jptr[i] = jac[i].data();
    }
    if (!t.cost->Evaluate(params.data(), r.data(), jptr.data())) continue;  // a failed term adds no curvature
    for (int i = 0; i < nb; ++i) {
      const ParameterBlock& bi = prog.block(t.blocks[i]);
      for (int j = 0; j < nb; ++j) {
        const ParameterBlock& bj = prog.block(t.blocks[j]);
        for (int ci = 0; ci < bi.size; ++ci)
          for (int cj = 0; cj < bj.size; ++cj) {
            const int gi = bi.offset + ci, gj = bj.offset + cj;
            if (gj > gi) continue;  // lower triangle only
            double s = 0;
            for (int k = 0; k < nr; ++k) s += jac[i][k * bi.size + ci] * jac[j][k * bj.size + cj];
            s *= dxdu[gi] * dxdu[gj];
            if (s != 0) trip.emplace_back(gi, gj, s);
          }
      }
    }
  }
  for (int k = 0; k < n; ++k) trip.emplace_back(k, k, jac_curv[k] + ridge);
  Eigen::SparseMatrix<double> h(n, n);
  h.setFromTriplets(trip.begin(), trip.end());  // duplicates are summed
  if (base.sheared()) {
    // H_sheared = A^T H A, A = d u_plain / d u = I + column e's shear slopes.
    std::vector<Eigen::Triplet<double>> at;
    for (int k = 0; k < n; ++k) at.emplace_back(k, k, 1.0);
    for (const auto& [row, slope] : base.ShearSlopes(u_in)) at.emplace_back(row, base.e_index(), slope);
    Eigen::SparseMatrix<double> a(n, n);
    a.setFromTriplets(at.begin(), at.end());
    Eigen::SparseMatrix<double> full = h.selfadjointView<Eigen::Lower>();
    Eigen::SparseMatrix<double> t = Eigen::SparseMatrix<double>(a.transpose()) * full * a;
    h = t.triangularView<Eigen::Lower>();
  }
  return h;
}

LaplacePreconditioned::Factor LaplacePreconditioned::ColumnsOf(const Eigen::SparseMatrix<double>& l) {
  Factor f;
  const int n = static_cast<int>(l.cols());
  f.start.assign(1, 0);
  f.inv_diag.resize(n);
  for (int j = 0; j < n; ++j) {
    bool diagonal = false;
    for (Eigen::SparseMatrix<double>::InnerIterator it(l, j); it; ++it) {
      if (it.row() == j) {
        f.inv_diag[j] = 1.0 / it.value();
        diagonal = true;
      } else if (it.row() > j) {
        f.row.push_back(static_cast<int>(it.row()));
        f.value.push_back(it.value());
      }
    }
    if (!diagonal) throw std::runtime_error("LaplacePreconditioned: the Cholesky factor has no diagonal");
    f.start.push_back(static_cast<int>(f.row.size()));
  }
  return f;
}

LaplacePreconditioned::LaplacePreconditioned(const SteLogDensity& base, const Eigen::VectorXd& u0)
    : base_(base), u0_(u0) {
  // A small ridge keeps flat directions (e.g. e under a uniform prior far from
  // the data's reach) factorisable; grow it until the factorisation succeeds.
  for (double ridge : {1e-8, 1e-6, 1e-4, 1e-2, 1.0}) {
    Eigen::SparseMatrix<double> h = GaussNewtonHessian(base, u0, ridge);
    llt_.compute(h.selfadjointView<Eigen::Lower>());
    if (llt_.info() == Eigen::Success) {
      ridge_ = ridge;
      factor_ = ColumnsOf(llt_.matrixL());
      return;
    }
  }
  throw std::runtime_error("LaplacePreconditioned: the Hessian at the MAP point cannot be factorised");
}

std::vector<std::string> LaplacePreconditioned::ParameterNames() const {
  std::vector<std::string> names;
  for (int i = 0; i < Dimension(); ++i) names.push_back("z." + std::to_string(i + 1));
  return names;
}

void LaplacePreconditioned::SolveLower(Eigen::VectorXd* b) const {
  double* x = b->data();
  const int n = static_cast<int>(factor_.inv_diag.size());
  for (int j = 0; j < n; ++j) {
    const double xj = x[j] * factor_.inv_diag[j];
    x[j] = xj;
    for (int k = factor_.start[j]; k < factor_.start[j + 1]; ++k) x[factor_.row[k]] -= factor_.value[k] * xj;
  }
}

void LaplacePreconditioned::SolveLowerAdjoint(Eigen::VectorXd* b) const {
  double* x = b->data();
  const int* row = factor_.row.data();
  const double* value = factor_.value.data();
  for (int j = static_cast<int>(factor_.inv_diag.size()) - 1; j >= 0; --j) {
    // Two partial sums halve the chain of dependent multiply-adds.
    double s0 = x[j], s1 = 0.0;
    int k = factor_.start[j];
    const int end = factor_.start[j + 1];
    for (; k + 1 < end; k += 2) {
      s0 -= value[k] * x[row[k]];
      s1 -= value[k + 1] * x[row[k + 1]];
    }
    if (k < end) s0 -= value[k] * x[row[k]];
    x[j] = (s0 + s1) * factor_.inv_diag[j];
  }
}

Eigen::VectorXd LaplacePreconditioned::ToBase(const Eigen::VectorXd& z) const {
  // u = u0 + P^T L^{-T} z.
  Eigen::VectorXd w = z;
  SolveLowerAdjoint(&w);
  return u0_ + llt_.permutationPinv() * w;
}

Eigen::VectorXd LaplacePreconditioned::FromBase(const Eigen::VectorXd& u) const {
  // z = L^T P (u - u0).
  Eigen::VectorXd w = llt_.permutationP() * (u - u0_);
  return llt_.matrixU() * w;
}

double LaplacePreconditioned::Evaluate(const Eigen::VectorXd& z, Eigen::VectorXd* grad) const {
  // Per-thread work space: this runs once per leapfrog step and should not allocate.
  thread_local Eigen::VectorXd w, u, gu;
  // u = u0 + P^T L^{-T} z.
  w = z;
  SolveLowerAdjoint(&w);
  u.noalias() = llt_.permutationPinv() * w;
  u += u0_;
  if (grad == nullptr) return base_.Evaluate(u, nullptr);
  const double lp = base_.Evaluate(u, &gu);
  if (!std::isfinite(lp)) return lp;
  // d/dz = (dU/dz)^T grad_u = L^{-1} P grad_u.
  w.noalias() = llt_.permutationP() * gu;
  SolveLower(&w);
  *grad = w;
  return lp;
}

}  // namespace ste::model
