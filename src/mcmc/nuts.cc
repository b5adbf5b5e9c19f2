// Multinomial NUTS with Stan's generalised no-U-turn criterion; see include/ste/mcmc/nuts.h.
#include "ste/mcmc/nuts.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ste::mcmc {
namespace {

double LogSumExp(double a, double b) {
  if (a == -INFINITY) return b;
  if (b == -INFINITY) return a;
  const double m = a > b ? a : b;
  return m + std::log(std::exp(a - m) + std::exp(b - m));
}

}  // namespace

NutsSampler::NutsSampler(const LogDensity& density, const NutsOptions& options)
    : density_(density),
      options_(options),
      dim_(density.Dimension()),
      step_size_(options.initial_step_size),
      step_adaptation_(options.adaptation),
      var_adaptation_(density.Dimension()),
      // The dense estimator holds a dim x dim matrix: only with a dense metric.
      covar_adaptation_(options.dense_metric ? density.Dimension() : 0) {
  if (dim_ < 1) {
    throw std::invalid_argument("NutsSampler: density.Dimension() = " + std::to_string(dim_) + ", must be >= 1");
  }
  if (options_.max_depth < 1) {
    throw std::invalid_argument("NutsSampler: max_depth = " + std::to_string(options_.max_depth) +
                                ", must be >= 1");
  }
  if (!(options_.initial_step_size > 0.0) || !std::isfinite(options_.initial_step_size)) {
    throw std::invalid_argument("NutsSampler: initial_step_size must be positive and finite");
  }
  if (options_.integrator == NutsOptions::kGaussianSplit) {
    if (options_.dense_metric)
      throw std::invalid_argument("NutsSampler: the Gaussian-split integrator needs the diagonal metric");
    if (!(options_.max_split_step_size > 0.0) || !std::isfinite(options_.max_split_step_size))
      throw std::invalid_argument("NutsSampler: max_split_step_size must be positive and finite");
    step_size_ = CapStepSize(step_size_);
  }
  reference_mean_ = Eigen::VectorXd::Zero(dim_);
  inv_metric_diag_ = Eigen::VectorXd::Ones(dim_);
  inv_metric_sqrt_diag_ = Eigen::VectorXd::Ones(dim_);
  if (options_.dense_metric) {  // dim^2 memory, dim^3 work: never for the diagonal metric
    inv_metric_dense_ = Eigen::MatrixXd::Identity(dim_, dim_);
    inv_metric_llt_.compute(inv_metric_dense_);
  }
  for (PhasePoint* z : {&z_, &z_fwd_, &z_bck_, &z_sample_, &z_propose_, &z_init_}) ResizePoint(z);
  for (Eigen::VectorXd* v : {&p_fwd_fwd_, &p_sharp_fwd_fwd_, &p_fwd_bck_, &p_sharp_fwd_bck_, &p_bck_fwd_,
                             &p_sharp_bck_fwd_, &p_bck_bck_, &p_sharp_bck_bck_, &rho_, &rho_fwd_, &rho_bck_,
                             &rho_extended_, &tmp_}) {
    v->setZero(dim_);
  }
  work_.resize(options_.max_depth + 1);
  for (TreeWork& w : work_) {
    ResizePoint(&w.z_propose_final);
    for (Eigen::VectorXd* v : {&w.p_init_end, &w.p_sharp_init_end, &w.rho_init, &w.p_final_beg,
                               &w.p_sharp_final_beg, &w.rho_final, &w.rho_extended}) {
      v->setZero(dim_);
    }
  }
}

void NutsSampler::ResizePoint(PhasePoint* z) const {
  z->q.setZero(dim_);
  z->p.setZero(dim_);
  z->grad.setZero(dim_);
}

void NutsSampler::SetInverseMetricDiag(const Eigen::VectorXd& inv_metric) {
  if (inv_metric.size() != dim_ || !inv_metric.allFinite() || !(inv_metric.array() > 0.0).all()) {
    throw std::invalid_argument("NutsSampler::SetInverseMetricDiag: need " + std::to_string(dim_) +
                                " positive finite entries");
  }
  inv_metric_diag_ = inv_metric;
  inv_metric_sqrt_diag_ = inv_metric.array().sqrt().inverse();
  if (options_.dense_metric) {
    inv_metric_dense_ = inv_metric.asDiagonal();
    inv_metric_llt_.compute(inv_metric_dense_);
  }
}

double NutsSampler::CapStepSize(double step_size) const {
  if (options_.integrator != NutsOptions::kGaussianSplit) return step_size;
  return std::min(step_size, options_.max_split_step_size);
}

void NutsSampler::SetInverseMetricDense(const Eigen::MatrixXd& inv_metric) {
  if (inv_metric.rows() != dim_ || inv_metric.cols() != dim_ || !inv_metric.allFinite()) {
    throw std::invalid_argument("NutsSampler::SetInverseMetricDense: need a finite " + std::to_string(dim_) +
                                "x" + std::to_string(dim_) + " matrix");
  }
  Eigen::LLT<Eigen::MatrixXd> llt(inv_metric);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("NutsSampler::SetInverseMetricDense: matrix is not positive definite");
  }
  inv_metric_dense_ = inv_metric;
  inv_metric_llt_ = llt;
  inv_metric_diag_ = inv_metric.diagonal();
  inv_metric_sqrt_diag_ = inv_metric_diag_.array().sqrt().inverse();
}

void NutsSampler::SampleMomentum(PhasePoint* z, Rng& rng) {
  for (int i = 0; i < dim_; ++i) z->p[i] = StdNormal(rng);
  if (options_.dense_metric) {
    // M^{-1} = L L^T, p = L^{-T} u has covariance (L L^T)^{-1} = M.
    inv_metric_llt_.matrixU().solveInPlace(z->p);
  } else {
    z->p.array() *= inv_metric_sqrt_diag_.array();
  }
}

void NutsSampler::PSharp(const Eigen::VectorXd& p, Eigen::VectorXd* p_sharp) const {
  if (options_.dense_metric) {
    p_sharp->noalias() = inv_metric_dense_ * p;
  } else {
    p_sharp->array() = inv_metric_diag_.array() * p.array();
  }
}

double NutsSampler::Hamiltonian(const PhasePoint& z) {
  double kinetic;
  if (options_.dense_metric) {
    tmp_.noalias() = inv_metric_dense_ * z.p;
    kinetic = 0.5 * z.p.dot(tmp_);
  } else {
    kinetic = 0.5 * (z.p.array().square() * inv_metric_diag_.array()).sum();
  }
  const double h = -z.log_density + kinetic;
  return std::isnan(h) ? INFINITY : h;
}

void NutsSampler::Leapfrog(PhasePoint* z, double epsilon) {
  z->p += (0.5 * epsilon) * z->grad;
  PSharp(z->p, &tmp_);
  z->q += epsilon * tmp_;
  ++num_evaluations_;
  z->log_density = density_.Evaluate(z->q, &z->grad);
  if (!std::isfinite(z->log_density) || !z->grad.allFinite()) {
    z->log_density = -INFINITY;  // divergence; the trajectory ends here
    return;
  }
  z->p += (0.5 * epsilon) * z->grad;
}

void NutsSampler::SplitStep(PhasePoint* z, double epsilon) {
  // Half kick with -grad R = grad log p + S^{-1} (q - mu).
  const auto kick = [&](PhasePoint* y) {
    y->p.array() += (0.5 * epsilon) * (y->grad.array() + (y->q - reference_mean_).array() / inv_metric_diag_.array());
  };
  kick(z);
  // Exact flow of H0 for time epsilon: q - mu = sqrt(S) w, p = pi / sqrt(S), (w, pi) rotated by epsilon.
  if (epsilon != split_epsilon_) {
    split_epsilon_ = epsilon;
    split_cos_ = std::cos(epsilon);
    split_sin_ = std::sin(epsilon);
  }
  const double c = split_cos_, s = split_sin_;
  for (int i = 0; i < dim_; ++i) {
    const double dq = z->q[i] - reference_mean_[i], sv = inv_metric_diag_[i];
    const double p = z->p[i];
    z->q[i] = reference_mean_[i] + c * dq + s * sv * p;
    z->p[i] = c * p - s * dq / sv;
  }
  ++num_evaluations_;
  z->log_density = density_.Evaluate(z->q, &z->grad);
  if (!std::isfinite(z->log_density) || !z->grad.allFinite()) {
    z->log_density = -INFINITY;  // divergence; the trajectory ends here
    return;
  }
  kick(z);
}

bool NutsSampler::Criterion(const Eigen::VectorXd& p_sharp_minus, const Eigen::VectorXd& p_sharp_plus,
                            const Eigen::VectorXd& rho) const {
  return p_sharp_plus.dot(rho) > 0.0 && p_sharp_minus.dot(rho) > 0.0;
}

bool NutsSampler::BuildTree(int depth, PhasePoint* z_propose, Eigen::VectorXd* p_sharp_beg,
                            Eigen::VectorXd* p_sharp_end, Eigen::VectorXd* rho, Eigen::VectorXd* p_beg,
                            Eigen::VectorXd* p_end, double H0, double sign, int* n_leapfrog,
                            double* log_sum_weight, double* sum_metro_prob, Rng& rng) {
  if (depth == 0) {
    Integrate(&z_, sign * step_size_);
    ++*n_leapfrog;
    const double h = Hamiltonian(z_);
    if (h - H0 > options_.max_energy_error) divergent_ = true;
    *log_sum_weight = LogSumExp(*log_sum_weight, H0 - h);
    *sum_metro_prob += (H0 - h > 0.0) ? 1.0 : std::exp(H0 - h);
    *z_propose = z_;
    PSharp(z_.p, p_sharp_beg);
    *p_sharp_end = *p_sharp_beg;
    *rho += z_.p;
    *p_beg = z_.p;
    *p_end = *p_beg;
    return !divergent_;
  }

  TreeWork& w = work_[depth];
  // Initial sub-tree.
  double log_sum_weight_init = -INFINITY;
  w.rho_init.setZero();
  if (!BuildTree(depth - 1, z_propose, p_sharp_beg, &w.p_sharp_init_end, &w.rho_init, p_beg, &w.p_init_end, H0,
                 sign, n_leapfrog, &log_sum_weight_init, sum_metro_prob, rng)) {
    return false;
  }
  // Final sub-tree.
  w.z_propose_final = z_;
  double log_sum_weight_final = -INFINITY;
  w.rho_final.setZero();
  if (!BuildTree(depth - 1, &w.z_propose_final, &w.p_sharp_final_beg, p_sharp_end, &w.rho_final,
                 &w.p_final_beg, p_end, H0, sign, n_leapfrog, &log_sum_weight_final, sum_metro_prob, rng)) {
    return false;
  }
  // Multinomial sample from the final sub-tree.
  const double log_sum_weight_subtree = LogSumExp(log_sum_weight_init, log_sum_weight_final);
  *log_sum_weight = LogSumExp(*log_sum_weight, log_sum_weight_subtree);
  if (log_sum_weight_final > log_sum_weight_subtree) {
    *z_propose = w.z_propose_final;
  } else {
    const double accept_prob = std::exp(log_sum_weight_final - log_sum_weight_subtree);
    if (Uniform01(rng) < accept_prob) *z_propose = w.z_propose_final;
  }
  // rho_subtree = rho_init + rho_final, kept in rho_extended for the first check.
  w.rho_extended = w.rho_init + w.rho_final;
  *rho += w.rho_extended;
  // No U-turn across the merged sub-tree...
  bool persist = Criterion(*p_sharp_beg, *p_sharp_end, w.rho_extended);
  // ... and between the two halves (extra checks of Stan >= 2.26).
  w.rho_extended = w.rho_init + w.p_final_beg;
  persist = persist && Criterion(*p_sharp_beg, w.p_sharp_final_beg, w.rho_extended);
  w.rho_extended = w.rho_final + w.p_init_end;
  persist = persist && Criterion(w.p_sharp_init_end, *p_sharp_end, w.rho_extended);
  return persist;
}

void NutsSampler::Transition(Draw& draw, Rng& rng) {
  z_.q = draw.theta;
  if (draw.grad.size() != dim_ || !std::isfinite(draw.log_density)) {
    ++num_evaluations_;
    z_.log_density = density_.Evaluate(z_.q, &z_.grad);
    if (!std::isfinite(z_.log_density) || !z_.grad.allFinite()) z_.log_density = -INFINITY;
  } else {
    z_.grad = draw.grad;
    z_.log_density = draw.log_density;
  }
  SampleMomentum(&z_, rng);
  last_step_size_ = step_size_;

  z_fwd_ = z_;
  z_bck_ = z_;
  z_sample_ = z_;
  z_propose_ = z_;
  p_fwd_fwd_ = z_.p;
  PSharp(z_.p, &p_sharp_fwd_fwd_);
  p_fwd_bck_ = z_.p;
  p_sharp_fwd_bck_ = p_sharp_fwd_fwd_;
  p_bck_fwd_ = z_.p;
  p_sharp_bck_fwd_ = p_sharp_fwd_fwd_;
  p_bck_bck_ = z_.p;
  p_sharp_bck_bck_ = p_sharp_fwd_fwd_;
  rho_ = z_.p;

  double log_sum_weight = 0.0;  // log(exp(H0 - H0))
  const double H0 = Hamiltonian(z_);
  int n_leapfrog = 0;
  double sum_metro_prob = 0.0;
  depth_ = 0;
  divergent_ = false;

  while (depth_ < options_.max_depth) {
    rho_fwd_.setZero();
    rho_bck_.setZero();
    bool valid_subtree;
    double log_sum_weight_subtree = -INFINITY;
    if (Uniform01(rng) > 0.5) {
      // Extend forward: the old tree becomes the backward half.
      z_ = z_fwd_;
      rho_bck_ = rho_;
      p_bck_fwd_ = p_fwd_bck_;
      p_sharp_bck_fwd_ = p_sharp_fwd_bck_;
      valid_subtree = BuildTree(depth_, &z_propose_, &p_sharp_fwd_bck_, &p_sharp_fwd_fwd_, &rho_fwd_, &p_fwd_bck_,
                                &p_fwd_fwd_, H0, 1.0, &n_leapfrog, &log_sum_weight_subtree, &sum_metro_prob, rng);
      z_fwd_ = z_;
    } else {
      z_ = z_bck_;
      rho_fwd_ = rho_;
      p_fwd_bck_ = p_bck_fwd_;
      p_sharp_fwd_bck_ = p_sharp_bck_fwd_;
      valid_subtree = BuildTree(depth_, &z_propose_, &p_sharp_bck_fwd_, &p_sharp_bck_bck_, &rho_bck_, &p_bck_fwd_,
                                &p_bck_bck_, H0, -1.0, &n_leapfrog, &log_sum_weight_subtree, &sum_metro_prob, rng);
      z_bck_ = z_;
    }
    if (!valid_subtree) break;
    ++depth_;

    if (log_sum_weight_subtree > log_sum_weight) {
      z_sample_ = z_propose_;
    } else {
      const double accept_prob = std::exp(log_sum_weight_subtree - log_sum_weight);
      if (Uniform01(rng) < accept_prob) z_sample_ = z_propose_;
    }
    log_sum_weight = LogSumExp(log_sum_weight, log_sum_weight_subtree);

    rho_ = rho_bck_ + rho_fwd_;
    bool persist = Criterion(p_sharp_bck_bck_, p_sharp_fwd_fwd_, rho_);
    rho_extended_ = rho_bck_ + p_fwd_bck_;
    persist = persist && Criterion(p_sharp_bck_bck_, p_sharp_fwd_bck_, rho_extended_);
    rho_extended_ = rho_fwd_ + p_bck_fwd_;
    persist = persist && Criterion(p_sharp_bck_fwd_, p_sharp_fwd_fwd_, rho_extended_);
    if (!persist) break;
  }

  n_leapfrog_ = n_leapfrog;
  accept_stat_ = n_leapfrog > 0 ? sum_metro_prob / n_leapfrog : 0.0;
  energy_ = Hamiltonian(z_sample_);

  draw.theta = z_sample_.q;
  draw.log_density = z_sample_.log_density;
  draw.grad = z_sample_.grad;
  draw.accept_stat = accept_stat_;

  if (adapting_) {
    step_size_ = CapStepSize(step_adaptation_.Learn(accept_stat_));
    bool updated;
    if (options_.dense_metric && !options_.adapt_metric) {
      updated = false;
    } else if (options_.dense_metric) {
      updated = covar_adaptation_.Learn(draw.theta, &inv_metric_dense_);
      if (updated) {
        Eigen::LLT<Eigen::MatrixXd> llt(inv_metric_dense_);
        if (llt.info() == Eigen::Success) {
          inv_metric_llt_ = llt;
          inv_metric_diag_ = inv_metric_dense_.diagonal();
          inv_metric_sqrt_diag_ = inv_metric_diag_.array().sqrt().inverse();
        } else {
          inv_metric_dense_ = inv_metric_llt_.reconstructedMatrix();
        }
      }
    } else if (!options_.adapt_metric) {
      updated = false;
    } else if (options_.integrator == NutsOptions::kGaussianSplit && options_.reference_tolerance > 1.0) {
      // Keep the initial reference (mu_0, S_0) wherever the window agrees with
      // it within the tolerance; take the window's mean and variance elsewhere.
      window_var_ = inv_metric_diag_;
      window_mean_ = reference_mean_;
      updated = var_adaptation_.Learn(draw.theta, &window_var_, &window_mean_);
      if (updated) {
        const double log_tol = std::log(options_.reference_tolerance);
        updated = false;  // the step size restarts only if the reference moved
        for (int i = 0; i < dim_; ++i) {
          const double sd0 = std::sqrt(initial_reference_var_[i]);
          const bool differs = std::fabs(std::log(window_var_[i] / initial_reference_var_[i])) > log_tol ||
                               std::fabs(window_mean_[i] - initial_reference_mean_[i]) > sd0;
          const double var = differs ? window_var_[i] : initial_reference_var_[i];
          const double mean = differs ? window_mean_[i] : initial_reference_mean_[i];
          updated = updated || var != inv_metric_diag_[i] || mean != reference_mean_[i];
          inv_metric_diag_[i] = var;
          reference_mean_[i] = mean;
        }
        inv_metric_sqrt_diag_ = inv_metric_diag_.array().sqrt().inverse();
      }
    } else {
      updated = var_adaptation_.Learn(draw.theta, &inv_metric_diag_,
                                      options_.integrator == NutsOptions::kGaussianSplit ? &reference_mean_ : nullptr);
      if (updated) inv_metric_sqrt_diag_ = inv_metric_diag_.array().sqrt().inverse();
    }
    if (updated) {
      InitStepSize(draw, rng);
      step_adaptation_.SetMu(std::log(10.0 * step_size_));
      step_adaptation_.Restart();
    }
  }
}

bool NutsSampler::InitStepSize(const Draw& at, Rng& rng) {
  if (!(step_size_ > 0.0) || step_size_ > 1e7 || std::isnan(step_size_)) return false;
  z_init_.q = at.theta;
  if (at.grad.size() == dim_ && std::isfinite(at.log_density)) {
    z_init_.grad = at.grad;
    z_init_.log_density = at.log_density;
  } else {
    ++num_evaluations_;
    z_init_.log_density = density_.Evaluate(z_init_.q, &z_init_.grad);
    if (!std::isfinite(z_init_.log_density) || !z_init_.grad.allFinite()) return false;
  }
  const double kLogAccept = std::log(0.8);
  auto one_step_delta_h = [&]() {
    z_ = z_init_;
    SampleMomentum(&z_, rng);
    const double h0 = Hamiltonian(z_);
    Integrate(&z_, step_size_);
    const double h = Hamiltonian(z_);
    return h0 - h;
  };
  double delta_h = one_step_delta_h();
  const int direction = delta_h > kLogAccept ? 1 : -1;
  while (true) {
    delta_h = one_step_delta_h();
    if (direction == 1 && !(delta_h > kLogAccept)) break;
    if (direction == -1 && !(delta_h < kLogAccept)) break;
    if (direction == 1 && CapStepSize(2.0 * step_size_) == step_size_) break;  // at the split cap
    step_size_ = CapStepSize(direction == 1 ? 2.0 * step_size_ : 0.5 * step_size_);
    if (step_size_ > 1e7) { step_size_ = 1e7; return false; }
    if (step_size_ < 1e-300) { step_size_ = 1e-300; return false; }
  }
  return true;
}

void NutsSampler::EngageAdaptation(int num_warmup, const Draw& init, Rng& rng) {
  adapting_ = true;
  initial_reference_var_ = inv_metric_diag_;
  initial_reference_mean_ = reference_mean_;
  step_adaptation_.SetMu(std::log(10.0 * step_size_));
  step_adaptation_.Restart();
  var_adaptation_.SetWindowParams(num_warmup, options_.adaptation);
  covar_adaptation_.SetWindowParams(num_warmup, options_.adaptation);
  InitStepSize(init, rng);
}

void NutsSampler::DisengageAdaptation() {
  if (adapting_) step_size_ = CapStepSize(step_adaptation_.Final());
  adapting_ = false;
}

AdaptationInfo NutsSampler::Adaptation() const {
  AdaptationInfo info;
  info.step_size = step_size_;
  info.dense = options_.dense_metric;
  if (options_.dense_metric) {
    info.inv_metric_dense = inv_metric_dense_;
  } else {
    info.inv_metric_diag = inv_metric_diag_;
  }
  return info;
}

std::vector<std::string> NutsSampler::StatNames() const {
  return {"accept_stat__", "stepsize__", "treedepth__", "n_leapfrog__", "divergent__", "energy__"};
}

std::vector<double> NutsSampler::Stats() const {
  return {accept_stat_, last_step_size_, static_cast<double>(depth_), static_cast<double>(n_leapfrog_),
          divergent_ ? 1.0 : 0.0, energy_};
}

}  // namespace ste::mcmc
