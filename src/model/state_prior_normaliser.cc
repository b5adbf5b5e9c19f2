#include "ste/model/state_prior_normaliser.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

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

namespace {

// The flight's terms that enter H, with their state columns: the terms of the
// trajectory prior (smoothness, Delta C_D) and the observations; which ones
// depend on the mass (the Delta C_D terms) is recorded so that the others are
// assembled once for all masses.
struct FlightTerms {
  std::unordered_map<int, int> local;  // state block -> first local state index
  int n = 0, bw = 1;       // 2 x steps; band half-width (h and V of one step are coupled)
  std::vector<int> prior_fixed, observations, mass_dependent;
};

FlightTerms CollectTerms(const SteModel& model, int flight) {
  const FlightLayout& lay = model.layout.at(flight);
  if (lay.mass_block < 0) throw std::invalid_argument("StateLogDet: the flight has no per-flight mass");
  const ModelProgram& prog = model.program;
  FlightTerms ft;
  for (size_t t = 0; t < lay.state_blocks.size(); ++t) ft.local[lay.state_blocks[t]] = static_cast<int>(2 * t);
  ft.n = static_cast<int>(2 * lay.state_blocks.size());
  // Only the flight's own range of terms: the cost stays linear in the flights.
  for (int k = lay.term_begin; k < lay.term_end; ++k) {
    const ResidualTerm& t = prog.terms()[k];
    if (t.flight != flight) continue;
    const bool prior = t.kind == ResidualTerm::kSmoothness || t.kind == ResidualTerm::kDragCoefficient;
    if (!prior && t.kind != ResidualTerm::kObservation) continue;
    int lo = ft.n, hi = -1;
    bool mass = false;
    for (int b : t.blocks) {
      if (b == lay.mass_block) mass = true;
      const auto it = ft.local.find(b);
      if (it != ft.local.end()) lo = std::min(lo, it->second), hi = std::max(hi, it->second + 1);
    }
    if (hi < 0) continue;
    ft.bw = std::max(ft.bw, hi - lo);
    (mass ? ft.mass_dependent : prior ? ft.prior_fixed : ft.observations).push_back(static_cast<int>(k));
  }
  return ft;
}

// Adds J^T J of term k at x (the states' columns) to a and, if given, b. A
// step the model cannot evaluate at the reference trajectory adds nothing
// here; the MAP reports it with its flight and step.
void AddGaussNewton(const ModelProgram& prog, const FlightTerms& ft, int k, const std::vector<double>& x,
                    BandMatrix* a, BandMatrix* b) {
  const ResidualTerm& t = prog.terms()[k];
  const int nr = t.cost->num_residuals(), nb = static_cast<int>(t.blocks.size());
  thread_local std::vector<const double*> params;
  thread_local std::vector<std::vector<double>> jac;
  thread_local std::vector<double*> jac_ptr;
  thread_local std::vector<double> r;
  params.assign(nb, nullptr);
  jac.resize(nb);
  jac_ptr.assign(nb, nullptr);
  thread_local std::vector<int> col;  // first local state index of each block, -1: not a state
  col.assign(nb, -1);
  for (int i = 0; i < nb; ++i) {
    params[i] = x.data() + prog.block(t.blocks[i]).offset;
    const auto it = ft.local.find(t.blocks[i]);
    if (it == ft.local.end()) continue;  // only the states' Jacobians
    col[i] = it->second;
    jac[i].assign(static_cast<size_t>(nr) * 2, 0.0);
    jac_ptr[i] = jac[i].data();
  }
  r.resize(nr);
  if (!t.cost->Evaluate(params.data(), r.data(), jac_ptr.data())) return;
  for (int b1 = 0; b1 < nb; ++b1) {
    if (!jac_ptr[b1]) continue;
    for (int b2 = 0; b2 < nb; ++b2) {
      if (!jac_ptr[b2]) continue;
      for (int c1 = 0; c1 < 2; ++c1)
        for (int c2 = 0; c2 < 2; ++c2) {
          const int i = col[b1] + c1, j = col[b2] + c2;
          if (j > i) continue;
          double sum = 0.0;
          for (int q = 0; q < nr; ++q) sum += jac[b1][q * 2 + c1] * jac[b2][q * 2 + c2];
          a->at(i, j) += sum;
          if (b) b->at(i, j) += sum;
        }
    }
  }
}

double HalfLogDet(BandMatrix h, int flight) {
  double log_det = 0.0;
  if (!h.LogDet(&log_det))
    throw std::runtime_error("StateLogDet: the trajectory prior of flight " + std::to_string(flight + 1) +
                             " is not positive definite");
  return 0.5 * log_det;
}

}  // namespace

std::array<std::vector<double>, 2> StateLogDets(const SteModel& model, int flight, const std::vector<double>& masses) {
  const FlightTerms ft = CollectTerms(model, flight);
  const ModelProgram& prog = model.program;
  std::vector<double> x = prog.initial();
  const int mass_offset = prog.block(model.layout[flight].mass_block).offset;
  // The mass-independent parts, once.
  BandMatrix prior(ft.n, ft.bw);
  for (int i = 0; i < ft.n; ++i) prior.at(i, i) = kLevelPrecision;
  for (int k : ft.prior_fixed) AddGaussNewton(prog, ft, k, x, &prior, nullptr);
  BandMatrix post = prior;
  for (int k : ft.observations) AddGaussNewton(prog, ft, k, x, &post, nullptr);
  std::array<std::vector<double>, 2> out;
  for (double m : masses) {
    x[mass_offset] = m;
    BandMatrix hp = prior, ho = post;
    for (int k : ft.mass_dependent) AddGaussNewton(prog, ft, k, x, &hp, &ho);
    out[0].push_back(HalfLogDet(std::move(hp), flight));
    out[1].push_back(HalfLogDet(std::move(ho), flight));
  }
  return out;
}

double StateLogDet(const SteModel& model, int flight, double mass_kg, StateHessian which) {
  return StateLogDets(model, flight, {mass_kg})[which == StateHessian::kPriorOnly ? 0 : 1][0];
}

std::array<LogNormaliserTable, 2> TabulateStateLogDets(const SteModel& model, int flight, double lower_kg,
                                                       double upper_kg, int points) {
  if (!(lower_kg > 0 && upper_kg > lower_kg) || points < 3)
    throw std::invalid_argument("TabulateStateLogDets: need 0 < lower < upper and at least 3 points");
  LogNormaliserTable t;
  t.log_m0 = std::log(lower_kg);
  t.dlog = (std::log(upper_kg) - t.log_m0) / (points - 1);
  std::vector<double> masses;
  for (int i = 0; i < points; ++i) masses.push_back(std::exp(t.log_m0 + i * t.dlog));
  auto phi = StateLogDets(model, flight, masses);
  std::array<LogNormaliserTable, 2> out = {t, t};
  out[0].phi = std::move(phi[0]);
  out[1].phi = std::move(phi[1]);
  return out;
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
