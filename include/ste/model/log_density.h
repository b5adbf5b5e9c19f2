// The STE model's posterior as an mcmc::LogDensity over unconstrained
// parameters: bounded parameters (C_D0 > 0, e in (e_min, e_max), masses in
// [OEW, MTOW]) are mapped through transforms with their log-Jacobians, and the
// value and gradient come from the model program's cost functions, the same
// ones Ceres minimises for the MAP point (for the kinematic model through
// their fused one-pass form, KinematicFusedGradient).
//
//   model::SteLogDensity target(model);
//   Eigen::VectorXd u0 = target.ToUnconstrained(map.x);
//   mcmc::SampleResult r = mcmc::RunChains(target, u0, options, {}, nullptr);
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "ste/mcmc/log_density.h"
#include "ste/mcmc/transforms.h"
#include "ste/model/kinematic_gradient.h"
#include "ste/model/ste_model.h"

namespace ste::model {

class SteLogDensity : public mcmc::LogDensity {
 public:
  // Keeps a reference: `model` must outlive this object.
  explicit SteLogDensity(const SteModel& model);

  int Dimension() const override { return static_cast<int>(transforms_.size()); }
  // log p(x(u) | data) + sum log|dx/du| up to a constant; -inf where the model
  // cannot be evaluated (the sampler rejects the point). Thread-safe.
  double Evaluate(const Eigen::VectorXd& u, Eigen::VectorXd* grad) const override;
  std::vector<std::string> ParameterNames() const override;

  // x -> u; x is clamped strictly inside its bounds first (a MAP on a bound has
  // no unconstrained image) by `inside` times the width (or 1e-9 relative).
  Eigen::VectorXd ToUnconstrained(const std::vector<double>& x, double inside = 1e-6) const;
  void ToConstrained(const Eigen::VectorXd& u, std::vector<double>* x) const;
  const SteModel& model() const { return model_; }
  // Threads for one gradient of the kinematic model (blocks of flights, OpenMP);
  // the value is the same for any number. Set before sampling.
  void SetGradientThreads(int threads) {
    if (fused_) fused_->SetThreads(threads);
  }

 private:
  bool GenericCost(const double* x, double* cost, double* grad) const;
  const SteModel& model_;
  std::vector<mcmc::Bijection> transforms_;
  std::unique_ptr<KinematicFusedGradient> fused_;  // null: the generic program path
  std::vector<int> terms_;  // generic path: the posterior's terms (not kMapOnly); empty: all
};

}  // namespace ste::model
