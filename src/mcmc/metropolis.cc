// Adaptive random-walk Metropolis; see include/ste/mcmc/metropolis.h.
#include "ste/mcmc/metropolis.h"

#include <cmath>
#include <stdexcept>

namespace ste::mcmc {

MetropolisSampler::MetropolisSampler(const LogDensity& density, const MetropolisOptions& options)
    : density_(density), options_(options), dim_(density.Dimension()), var_adaptation_(density.Dimension()) {
  if (dim_ < 1) {
    throw std::invalid_argument("MetropolisSampler: density.Dimension() = " + std::to_string(dim_) +
                                ", must be >= 1");
  }
  default_scale_ = options_.initial_scale > 0.0 ? options_.initial_scale : 2.38 / std::sqrt(double(dim_));
  scale_ = default_scale_;
  last_scale_ = scale_;
  var_ = Eigen::VectorXd::Ones(dim_);
  sd_ = Eigen::VectorXd::Ones(dim_);
  proposal_.setZero(dim_);
}

void MetropolisSampler::Transition(Draw& draw, Rng& rng) {
  last_scale_ = scale_;
  for (int i = 0; i < dim_; ++i) proposal_[i] = draw.theta[i] + scale_ * sd_[i] * StdNormal(rng);
  ++num_evaluations_;
  double lp = density_.Evaluate(proposal_, nullptr);
  if (!std::isfinite(lp)) lp = -INFINITY;
  const double log_ratio = lp - draw.log_density;
  accept_stat_ = std::isnan(log_ratio) ? 0.0 : (log_ratio >= 0.0 ? 1.0 : std::exp(log_ratio));
  if (lp > -INFINITY && std::log(UniformOpen01(rng)) < log_ratio) {
    draw.theta = proposal_;
    draw.log_density = lp;
  } else if (lp == -INFINITY) {
    UniformOpen01(rng);  // keep the random stream aligned whatever the outcome
  }
  draw.accept_stat = accept_stat_;

  if (adapting_) {
    ++adapt_counter_;
    scale_ *= std::exp(std::pow(adapt_counter_ + 1.0, -0.6) * (accept_stat_ - options_.target_accept));
    if (var_adaptation_.Learn(draw.theta, &var_)) {
      sd_ = var_.array().sqrt();
      scale_ = default_scale_;
      adapt_counter_ = 0;
    }
  }
}

void MetropolisSampler::EngageAdaptation(int num_warmup, const Draw& init, Rng& rng) {
  adapting_ = true;
  adapt_counter_ = 0;
  var_adaptation_.SetWindowParams(num_warmup, options_.adaptation);
}

AdaptationInfo MetropolisSampler::Adaptation() const {
  AdaptationInfo info;
  info.step_size = scale_;
  info.dense = false;
  info.inv_metric_diag = var_;
  return info;
}

}  // namespace ste::mcmc
