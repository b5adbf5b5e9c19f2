#include "ste/model/state_prior_normaliser.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ste::model {
namespace {

// Reference for the levels of h [m] and V [m/s], which neither the smoothness
// nor the Delta C_D term pins (precision per state; sd 1,000).
constexpr double kLevelPrecision = 1e-6;

// Symmetric band matrix, lower band stored row by row: a(i, i - k) for k <= bw.
class BandMatrix {
 public:
  BandMatrix(int n, int bw) : n_(n), bw_(bw), a_(static_cast<size_t>(n) * (bw + 1), 0.0) {}
  double& at(int i, int j) { return a_[static_cast<size_t>(i) * (bw_ + 1) + (i - j)]; }  // j <= i, i - j <= bw
  int bandwidth() const { return bw_; }
  // log det by the banded Cholesky factorisation (in place); false if not
  // positive definite.
  bool LogDet(double* log_det) {
    double sum = 0.0;
    for (int i = 0; i < n_; ++i) {
      const int j0 = std::max(0, i - bw_);
      for (int j = j0; j <= i; ++j) {
        double s = at(i, j);
        for (int k = std::max(j0, j - bw_); k < j; ++k) s -= at(i, k) * at(j, k);
        if (j == i) {
          if (!(s > 0.0)) return false;
          at(i, i) = std::sqrt(s);
          sum += std::log(at(i, i));
        } else {
          at(i, j) = s / at(j, j);
        }
      }
    }
    *log_det = 2.0 * sum;
    return true;
  }

 private:
  int n_, bw_;
  std::vector<double> a_;
};

}  // namespace

double LogNormaliserTable::Value(double mass_kg, double* dphi_dm) const {
  const int n = static_cast<int>(phi.size());
  const double u = std::log(mass_kg);
  auto slope = [&](int i) {  // dphi/du at node i
    if (i == 0) return (phi[1] - phi[0]) / dlog;
    if (i == n - 1) return (phi[n - 1] - phi[n - 2]) / dlog;
    return (phi[i + 1] - phi[i - 1]) / (2.0 * dlog);
  };
  double value = 0.0, dphi_du = 0.0;
  const double s = (u - log_m0) / dlog;
  if (s <= 0.0 || s >= n - 1) {
    const int i = s <= 0.0 ? 0 : n - 1;
    dphi_du = slope(i);
    value = phi[i] + dphi_du * (u - (log_m0 + i * dlog));
  } else {
    const int i = std::min(static_cast<int>(s), n - 2);
    const double t = s - i, t2 = t * t, t3 = t2 * t;
    const double m0 = slope(i) * dlog, m1 = slope(i + 1) * dlog;
    value = (2 * t3 - 3 * t2 + 1) * phi[i] + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * phi[i + 1] + (t3 - t2) * m1;
    const double dv_dt = (6 * t2 - 6 * t) * phi[i] + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * phi[i + 1] +
                         (3 * t2 - 2 * t) * m1;
    dphi_du = dv_dt / dlog;
  }
  if (dphi_dm) *dphi_dm = dphi_du / mass_kg;
  return value;
}

double StateLogDet(const SteModel& model, int flight, double mass_kg, StateHessian which) {
  const FlightLayout& lay = model.layout.at(flight);
  if (lay.mass_block < 0) throw std::invalid_argument("StateLogDet: the flight has no per-flight mass");
  const ModelProgram& prog = model.program;
  std::vector<double> x = prog.initial();
  x[prog.block(lay.mass_block).offset] = mass_kg;

  // Local index of each state block's first element.
  std::vector<int> local(prog.blocks().size(), -1);
  for (size_t t = 0; t < lay.state_blocks.size(); ++t) local[lay.state_blocks[t]] = static_cast<int>(2 * t);
  const int n = static_cast<int>(2 * lay.state_blocks.size());

  std::vector<int> terms;
  int bw = 1;  // h and V of one step are coupled
  for (size_t k = 0; k < prog.terms().size(); ++k) {
    const ResidualTerm& t = prog.terms()[k];
    if (t.flight != flight) continue;
    const bool prior = t.kind == ResidualTerm::kSmoothness || t.kind == ResidualTerm::kDragCoefficient;
    const bool obs = t.kind == ResidualTerm::kObservation && which == StateHessian::kWithObservations;
    if (!prior && !obs) continue;
    int lo = n, hi = -1;
    for (int b : t.blocks)
      if (local[b] >= 0) lo = std::min(lo, local[b]), hi = std::max(hi, local[b] + 1);
    if (hi < 0) continue;
    bw = std::max(bw, hi - lo);
    terms.push_back(static_cast<int>(k));
  }
  BandMatrix h(n, bw);
  for (int i = 0; i < n; ++i) h.at(i, i) = kLevelPrecision;

  std::vector<const double*> params;
  std::vector<std::vector<double>> jac;
  std::vector<double*> jac_ptr;
  std::vector<double> r;
  for (int k : terms) {
    const ResidualTerm& t = prog.terms()[k];
    const int nr = t.cost->num_residuals();
    params.assign(t.blocks.size(), nullptr);
    jac.resize(t.blocks.size());
    jac_ptr.assign(t.blocks.size(), nullptr);
    for (size_t b = 0; b < t.blocks.size(); ++b) {
      params[b] = x.data() + prog.block(t.blocks[b]).offset;
      if (local[t.blocks[b]] < 0 || prog.block(t.blocks[b]).size != 2) continue;  // only the states' Jacobians
      jac[b].assign(static_cast<size_t>(nr) * 2, 0.0);
      jac_ptr[b] = jac[b].data();
    }
    r.resize(nr);
    // A step the model cannot evaluate at the reference trajectory adds no
    // curvature here; the MAP reports it with its flight and step.
    if (!t.cost->Evaluate(params.data(), r.data(), jac_ptr.data())) continue;
    // H += J^T J over the term's state columns.
    for (size_t b1 = 0; b1 < t.blocks.size(); ++b1) {
      if (!jac_ptr[b1]) continue;
      for (size_t b2 = 0; b2 < t.blocks.size(); ++b2) {
        if (!jac_ptr[b2]) continue;
        for (int c1 = 0; c1 < 2; ++c1)
          for (int c2 = 0; c2 < 2; ++c2) {
            const int i = local[t.blocks[b1]] + c1, j = local[t.blocks[b2]] + c2;
            if (j > i) continue;
            double s = 0.0;
            for (int q = 0; q < nr; ++q) s += jac[b1][q * 2 + c1] * jac[b2][q * 2 + c2];
            h.at(i, j) += s;
          }
      }
    }
  }
  double log_det = 0.0;
  if (!h.LogDet(&log_det))
    throw std::runtime_error("StateLogDet: the trajectory prior of flight " + std::to_string(flight + 1) +
                             " is not positive definite");
  return 0.5 * log_det;
}

LogNormaliserTable TabulateStatePriorNormaliser(const SteModel& model, int flight, double lower_kg, double upper_kg,
                                                StateHessian which, int points) {
  if (!(lower_kg > 0 && upper_kg > lower_kg) || points < 3)
    throw std::invalid_argument("TabulateStatePriorNormaliser: need 0 < lower < upper and at least 3 points");
  LogNormaliserTable t;
  t.log_m0 = std::log(lower_kg);
  t.dlog = (std::log(upper_kg) - t.log_m0) / (points - 1);
  for (int i = 0; i < points; ++i)
    t.phi.push_back(StateLogDet(model, flight, std::exp(t.log_m0 + i * t.dlog), which));
  return t;
}

MassLogDetCost::MassLogDetCost(LogNormaliserTable table, int sign)
    : table_(std::move(table)), sign_(sign < 0 ? -1.0 : 1.0), offset_(0.0) {
  // The cubic Hermite stays within the node values' range up to its overshoot:
  // a margin of 1 plus the range keeps sign * phi + offset positive.
  const auto [lo, hi] = std::minmax_element(table_.phi.begin(), table_.phi.end());
  offset_ = (sign_ < 0 ? *hi : -*lo) + 1.0 + (*hi - *lo);
}

bool MassLogDetCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  double dphi = 0.0;
  const double half_r2 = sign_ * table_.Value(parameters[0][0], &dphi) + offset_;
  if (!(half_r2 > 0.0)) return false;  // far outside the tabulated masses
  residuals[0] = std::sqrt(2.0 * half_r2);
  if (jacobians && jacobians[0]) jacobians[0][0] = sign_ * dphi / residuals[0];
  return true;
}

}  // namespace ste::model
