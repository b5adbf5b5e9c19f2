// Sampler interface shared by NUTS and random-walk Metropolis.
//
// After stan-dev/stan src/stan/mcmc/base_mcmc.hpp: one Transition() that moves
// a Draw in place, plus optional per-draw statistics with Stan's `__` names
// (lp__ is the Draw's log_density and is added by the runner, see run.h).
// Warm-up adaptation is switched on with EngageAdaptation() and frozen with
// DisengageAdaptation(); during warm-up every Transition() also adapts.
//
// Example:
//   ste::mcmc::NutsSampler nuts(density, {});
//   ste::mcmc::Rng rng = ste::mcmc::MakeChainRng(1, 0);
//   ste::mcmc::Draw d = ste::mcmc::MakeDraw(density, theta0);
//   nuts.EngageAdaptation(500, d, rng);
//   for (int i = 0; i < 500; ++i) nuts.Transition(d, rng);
//   nuts.DisengageAdaptation();
//   for (int i = 0; i < 1000; ++i) { nuts.Transition(d, rng); use(d.theta, nuts.Stats()); }
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ste/mcmc/log_density.h"
#include "ste/mcmc/rng.h"

namespace ste::mcmc {

// State of a chain: position in unconstrained space, its log density and gradient.
struct Draw {
  Eigen::VectorXd theta;
  double log_density = -INFINITY;
  Eigen::VectorXd grad;       // d log_density / d theta (empty for gradient-free samplers)
  double accept_stat = 0.0;   // of the transition that produced this draw
};

// Evaluates `density` at theta (with gradient if `with_gradient`). A non-finite
// gradient turns the log density into -inf.
inline Draw MakeDraw(const LogDensity& density, const Eigen::VectorXd& theta, bool with_gradient = true) {
  Draw d;
  d.theta = theta;
  if (with_gradient) {
    d.grad.setZero(theta.size());
    d.log_density = density.Evaluate(theta, &d.grad);
    if (!std::isfinite(d.log_density) || !d.grad.allFinite()) d.log_density = -INFINITY;
  } else {
    d.log_density = density.Evaluate(theta, nullptr);
    if (!std::isfinite(d.log_density)) d.log_density = -INFINITY;
  }
  return d;
}

// Result of warm-up: step size (NUTS) or proposal scale (Metropolis) and the
// inverse metric (NUTS) or proposal variance (Metropolis).
struct AdaptationInfo {
  double step_size = NAN;
  bool dense = false;
  Eigen::VectorXd inv_metric_diag;   // set when !dense
  Eigen::MatrixXd inv_metric_dense;  // set when dense
};

class Sampler {
 public:
  virtual ~Sampler() = default;

  // Moves `draw` to the next state of the chain. Never throws on numerical
  // trouble: a non-finite density is a rejection or divergence.
  // Precondition: draw.theta has the density's dimension and a finite log_density.
  virtual void Transition(Draw& draw, Rng& rng) = 0;

  // Names and values of the statistics of the last transition (same order).
  virtual std::vector<std::string> StatNames() const { return {}; }
  virtual std::vector<double> Stats() const { return {}; }

  // Starts warm-up adaptation for `num_warmup` transitions from `init`.
  virtual void EngageAdaptation(int num_warmup, const Draw& init, Rng& rng) {}
  // Freezes the tuning parameters (final step size etc.).
  virtual void DisengageAdaptation() {}
  virtual AdaptationInfo Adaptation() const { return {}; }

  // Properties of the last transition used by the runner's counters.
  virtual bool LastDivergent() const { return false; }
  virtual bool LastHitMaxDepth() const { return false; }

  // Number of density evaluations so far (with gradient for NUTS).
  int64_t NumEvaluations() const { return num_evaluations_; }

 protected:
  int64_t num_evaluations_ = 0;
};

}  // namespace ste::mcmc
