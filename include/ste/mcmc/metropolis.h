// Adaptive random-walk Metropolis with a diagonal Gaussian proposal
//   theta' = theta + scale * sqrt(var) .* z,  z ~ N(0, I).
// Warm-up (EngageAdaptation): log(scale) follows a Robbins-Monro recursion
// towards the target acceptance rate (0.234, Roberts, Gelman & Gilks 1997),
//   log scale += (t + 1)^-0.6 * (accept_stat - target),
// and var is re-estimated from the draws in Stan's doubling windows (same
// schedule and regularisation as the NUTS metric); after each window the scale
// restarts at 2.38 / sqrt(n). After warm-up both are frozen, so the chain is a
// plain Metropolis chain with a fixed proposal. Gradient-free: Draw::grad is unused.
//
// Example:
//   ste::mcmc::MetropolisSampler rwm(density, {});
//   ste::mcmc::Draw d = ste::mcmc::MakeDraw(density, theta0, /*with_gradient=*/false);
//   rwm.EngageAdaptation(1000, d, rng);  ...  rwm.DisengageAdaptation();
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ste/mcmc/adaptation.h"
#include "ste/mcmc/sampler.h"

namespace ste::mcmc {

struct MetropolisOptions {
  double target_accept = 0.234;
  double initial_scale = 0.0;  // 0: 2.38 / sqrt(n)
  AdaptationOptions adaptation;  // only the window parameters are used
};

class MetropolisSampler : public Sampler {
 public:
  // @throw std::invalid_argument if density.Dimension() < 1.
  MetropolisSampler(const LogDensity& density, const MetropolisOptions& options);

  void Transition(Draw& draw, Rng& rng) override;
  std::vector<std::string> StatNames() const override { return {"accept_stat__", "stepsize__"}; }
  std::vector<double> Stats() const override { return {accept_stat_, last_scale_}; }

  void EngageAdaptation(int num_warmup, const Draw& init, Rng& rng) override;
  void DisengageAdaptation() override { adapting_ = false; }
  AdaptationInfo Adaptation() const override;

  double scale() const { return scale_; }
  const Eigen::VectorXd& proposal_variance() const { return var_; }

 private:
  const LogDensity& density_;
  MetropolisOptions options_;
  int dim_;
  double default_scale_;
  double scale_;
  double last_scale_;
  Eigen::VectorXd var_, sd_, proposal_;
  double accept_stat_ = 0.0;
  bool adapting_ = false;
  int adapt_counter_ = 0;
  VarianceAdaptation var_adaptation_;
};

}  // namespace ste::mcmc
