// Stan-style warm-up adaptation; see include/ste/mcmc/adaptation.h.
#include "ste/mcmc/adaptation.h"

#include <cmath>

namespace ste::mcmc {

double StepSizeAdaptation::Learn(double accept_stat) {
  counter_ += 1.0;
  if (!(accept_stat <= 1.0)) accept_stat = std::isnan(accept_stat) ? 0.0 : 1.0;
  const double eta = 1.0 / (counter_ + options_.t0);
  s_bar_ = (1.0 - eta) * s_bar_ + eta * (options_.target_accept - accept_stat);
  const double x = mu_ - s_bar_ * std::sqrt(counter_) / options_.gamma;
  const double x_eta = std::pow(counter_, -options_.kappa);
  x_bar_ = (1.0 - x_eta) * x_bar_ + x_eta * x;
  return std::exp(x);
}

double StepSizeAdaptation::Final() const { return std::exp(x_bar_); }

void WindowedAdaptation::SetWindowParams(int num_warmup, const AdaptationOptions& options) {
  num_warmup_ = num_warmup;
  init_buffer_ = options.init_buffer;
  term_buffer_ = options.term_buffer;
  base_window_ = options.base_window;
  if (num_warmup < 20) {
    // Too short: keep the nominal buffers, so no window ever opens (as Stan).
    Restart();
    return;
  }
  if (init_buffer_ + base_window_ + term_buffer_ > num_warmup) {
    init_buffer_ = static_cast<int>(0.15 * num_warmup);
    term_buffer_ = static_cast<int>(0.1 * num_warmup);
    base_window_ = num_warmup - (init_buffer_ + term_buffer_);
  }
  Restart();
}

void WindowedAdaptation::Restart() {
  window_counter_ = 0;
  window_size_ = base_window_;
  next_window_ = init_buffer_ + window_size_ - 1;
}

bool WindowedAdaptation::InAdaptationWindow() const {
  return window_counter_ >= init_buffer_ && window_counter_ < num_warmup_ - term_buffer_ &&
         window_counter_ != num_warmup_;
}

bool WindowedAdaptation::EndOfAdaptationWindow() const {
  return window_counter_ == next_window_ && window_counter_ != num_warmup_;
}

void WindowedAdaptation::ComputeNextWindow() {
  if (next_window_ == num_warmup_ - term_buffer_ - 1) return;
  window_size_ *= 2;
  next_window_ = window_counter_ + window_size_;
  if (next_window_ != num_warmup_ - term_buffer_ - 1) {
    const int next_boundary = next_window_ + 2 * window_size_;
    if (next_boundary >= num_warmup_ - term_buffer_) next_window_ = num_warmup_ - term_buffer_ - 1;
  }
}

void WelfordVariance::Restart(int n) {
  num_samples_ = 0;
  mean_.setZero(n);
  m2_.setZero(n);
  delta_.setZero(n);
}

void WelfordVariance::Add(const Eigen::VectorXd& q) {
  ++num_samples_;
  delta_ = q - mean_;
  mean_ += delta_ / num_samples_;
  m2_.array() += (q - mean_).array() * delta_.array();
}

void WelfordVariance::SampleVariance(Eigen::VectorXd* var) const {
  if (num_samples_ > 1) *var = m2_ / (num_samples_ - 1.0);
}

void WelfordCovariance::Restart(int n) {
  num_samples_ = 0;
  mean_.setZero(n);
  delta_.setZero(n);
  m2_.setZero(n, n);
}

void WelfordCovariance::Add(const Eigen::VectorXd& q) {
  ++num_samples_;
  delta_ = q - mean_;
  mean_ += delta_ / num_samples_;
  m2_.noalias() += (q - mean_) * delta_.transpose();
}

void WelfordCovariance::SampleCovariance(Eigen::MatrixXd* covar) const {
  if (num_samples_ > 1) *covar = m2_ / (num_samples_ - 1.0);
}

bool VarianceAdaptation::Learn(const Eigen::VectorXd& q, Eigen::VectorXd* var, Eigen::VectorXd* mean) {
  if (InAdaptationWindow()) estimator_.Add(q);
  if (EndOfAdaptationWindow()) {
    ComputeNextWindow();
    Eigen::VectorXd v = *var;
    estimator_.SampleVariance(&v);
    const double n = estimator_.NumSamples();
    v = (n / (n + 5.0)) * v + Eigen::VectorXd::Constant(dim_, 1e-3 * (5.0 / (n + 5.0)));
    if (v.allFinite() && (v.array() > 0.0).all()) {
      *var = v;
      if (mean && n > 1 && estimator_.Mean().allFinite()) *mean = estimator_.Mean();
    }
    estimator_.Restart(dim_);
    ++window_counter_;
    return true;
  }
  ++window_counter_;
  return false;
}

bool CovarianceAdaptation::Learn(const Eigen::VectorXd& q, Eigen::MatrixXd* covar) {
  if (InAdaptationWindow()) estimator_.Add(q);
  if (EndOfAdaptationWindow()) {
    ComputeNextWindow();
    Eigen::MatrixXd c = *covar;
    estimator_.SampleCovariance(&c);
    const double n = estimator_.NumSamples();
    c = (n / (n + 5.0)) * c + 1e-3 * (5.0 / (n + 5.0)) * Eigen::MatrixXd::Identity(dim_, dim_);
    c = 0.5 * (c + c.transpose()).eval();  // exact symmetry (Welford's update is not)
    if (c.allFinite()) *covar = c;
    estimator_.Restart(dim_);
    ++window_counter_;
    return true;
  }
  ++window_counter_;
  return false;
}

}  // namespace ste::mcmc
