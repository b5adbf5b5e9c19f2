// Warm-up adaptation as in Stan (stan-dev/stan src/stan/mcmc/stepsize_adaptation.hpp,
// windowed_adaptation.hpp, var_adaptation.hpp, covar_adaptation.hpp):
//  - step size by Nesterov dual averaging (Hoffman & Gelman 2014, Sec. 3.2) towards
//    a target acceptance statistic;
//  - inverse metric from the variance (or covariance) of the draws in a series of
//    doubling windows between an initial fast buffer and a terminal fast buffer,
//    regularised towards 1e-3 * I as Stan: (n/(n+5)) var + 1e-3 * 5/(n+5).
// When init_buffer + base_window + term_buffer > num_warmup the buffers become
// 15% / 75% / 10% of num_warmup; with num_warmup < 20 no metric adaptation happens.
//
// Example (what NutsSampler does after every warm-up transition):
//   StepSizeAdaptation ss(opts);  ss.SetMu(std::log(10 * eps));  ss.Restart();
//   VarianceAdaptation va(n);     va.SetWindowParams(num_warmup, opts);
//   eps = ss.Learn(accept_stat);
//   if (va.Learn(theta, &inv_metric)) { /* re-init eps, SetMu, Restart */ }
#pragma once

#include <Eigen/Core>

namespace ste::mcmc {

struct AdaptationOptions {
  double target_accept = 0.8;  // delta
  double gamma = 0.05;
  double t0 = 10.0;
  double kappa = 0.75;
  int init_buffer = 75;
  int term_buffer = 50;
  int base_window = 25;
};

// Dual averaging of log step size.
class StepSizeAdaptation {
 public:
  explicit StepSizeAdaptation(const AdaptationOptions& options = {}) : options_(options) {}
  void SetMu(double mu) { mu_ = mu; }
  void Restart() { counter_ = 0; s_bar_ = 0.0; x_bar_ = 0.0; }
  // Updates with the acceptance statistic of the last transition; returns the new step size.
  double Learn(double accept_stat);
  // Final step size exp(x_bar) to use after warm-up.
  double Final() const;

 private:
  AdaptationOptions options_;
  double mu_ = 0.0;
  double counter_ = 0.0;
  double s_bar_ = 0.0;
  double x_bar_ = 0.0;
};

// Schedule of the slow (metric) adaptation windows.
class WindowedAdaptation {
 public:
  // Sets the schedule for `num_warmup` iterations (shrinks the buffers for short warm-ups).
  void SetWindowParams(int num_warmup, const AdaptationOptions& options);
  void Restart();
  int init_buffer() const { return init_buffer_; }
  int term_buffer() const { return term_buffer_; }
  int base_window() const { return base_window_; }

 protected:
  bool InAdaptationWindow() const;
  bool EndOfAdaptationWindow() const;
  void ComputeNextWindow();

  int num_warmup_ = 0;
  int init_buffer_ = 75;
  int term_buffer_ = 50;
  int base_window_ = 25;
  int window_counter_ = 0;
  int window_size_ = 25;
  int next_window_ = 0;
};

// Running mean / variance (Welford).
class WelfordVariance {
 public:
  explicit WelfordVariance(int n = 0) { Restart(n); }
  void Restart(int n);
  void Add(const Eigen::VectorXd& q);
  int NumSamples() const { return num_samples_; }
  void SampleVariance(Eigen::VectorXd* var) const;  // ddof = 1
  const Eigen::VectorXd& Mean() const { return mean_; }

 private:
  int num_samples_ = 0;
  Eigen::VectorXd mean_, m2_, delta_;
};

class WelfordCovariance {
 public:
  explicit WelfordCovariance(int n = 0) { Restart(n); }
  void Restart(int n);
  void Add(const Eigen::VectorXd& q);
  int NumSamples() const { return num_samples_; }
  void SampleCovariance(Eigen::MatrixXd* covar) const;  // ddof = 1

 private:
  int num_samples_ = 0;
  Eigen::VectorXd mean_, delta_;
  Eigen::MatrixXd m2_;
};

// Diagonal inverse metric from windowed variances.
class VarianceAdaptation : public WindowedAdaptation {
 public:
  explicit VarianceAdaptation(int dim = 0) : estimator_(dim), dim_(dim) {}
  // Adds q if inside a window; at a window end writes the regularised variance
  // into *var (and the window's mean into *mean if not null), restarts the
  // estimator and returns true.
  bool Learn(const Eigen::VectorXd& q, Eigen::VectorXd* var, Eigen::VectorXd* mean = nullptr);

 private:
  WelfordVariance estimator_;
  int dim_;
};

// Dense inverse metric from windowed covariances.
class CovarianceAdaptation : public WindowedAdaptation {
 public:
  explicit CovarianceAdaptation(int dim = 0) : estimator_(dim), dim_(dim) {}
  bool Learn(const Eigen::VectorXd& q, Eigen::MatrixXd* covar);

 private:
  WelfordCovariance estimator_;
  int dim_;
};

}  // namespace ste::mcmc
