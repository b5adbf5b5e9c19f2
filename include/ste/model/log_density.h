// The STE model's posterior as an mcmc::LogDensity over unconstrained
// parameters: bounded parameters (C_D0 > 0 through exp or a softplus, e in
// (e_min, e_max) through a probit, masses in [OEW, MTOW] through a logistic) are
// mapped through transforms with their log-Jacobians, and the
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
#include <utility>
#include <vector>

#include "ste/mcmc/log_density.h"
#include "ste/mcmc/transforms.h"
#include "ste/model/kinematic_gradient.h"
#include "ste/model/shear_path.h"
#include "ste/model/ste_model.h"

namespace ste::model {

// How C_D0 > 0 is mapped to the sampler's coordinate (mcmc/transforms.h).
//  kLog       x = exp(u): for a C_D0 many sd from 0, where the softplus's
//             linear part makes C_D0 Gaussian in u and the chains adapt worse
//             (occasional divergences, smaller steps).
//  kSoftplus  x = c log(1 + exp(u)), c = 5 % of the prior mean (0.001 for the
//             default 0.02): for a posterior piled against 0, where exp makes
//             the far side the log of a half-normal, whose curvature grows as
//             x^2 / sd^2 and forces the step size down (divergences); under
//             the softplus that side is Gaussian.
enum class Cd0Transform { kLog, kSoftplus };
// The scale c of C_D0's softplus transform.
double Cd0SoftplusScale(double cd0_prior_mean);

class SteLogDensity : public mcmc::LogDensity {
 public:
  // Keeps a reference: `model` must outlive this object.
  explicit SteLogDensity(const SteModel& model, Cd0Transform cd0_transform = Cd0Transform::kLog);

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

  // Shear along e, the weakly identified direction. e is fixed by its prior far
  // more than by the data, and as it moves, the conditional mode of C_D0 and of
  // the masses moves along a curved path (C_D0 trades against k(e), the masses
  // against k m^2; through the bounded transforms the path is S-shaped). A
  // whitening at one point follows a straight line only (the whitened Hessian
  // is the identity in every direction but those along e, where its
  // eigenvalues vary widely from draw to draw). With the shear set, the sampler's coordinate of each
  // parameter j in `params` is
  //   v_j = u_j - s_j(u_e),
  // u the plain unconstrained point, s_j a path (ShearPaths) through (knots_ue[i],
  // shifts[j][i]) (the conditional mode's path). (v, u_e) -> (u, u_e) is
  // triangular with unit diagonal, so the density is unchanged: no Jacobian term.
  // @throw std::invalid_argument without a polar block, for an index out of
  // range or equal to e's, or mismatched sizes.
  void SetShearAlongE(const std::vector<int>& params, const std::vector<double>& knots_ue,
                      const std::vector<std::vector<double>>& shifts);
  bool sheared() const { return !shear_params_.empty(); }
  // The plain unconstrained point (log C_D0, probit e, logit masses, ...) of a
  // sampler point, and back.
  Eigen::VectorXd ToPlain(const Eigen::VectorXd& u) const;
  Eigen::VectorXd FromPlain(const Eigen::VectorXd& w) const;
  // The shear's Jacobian d u_plain / d u at u: the identity plus ds_j/du_e at
  // (params[j], e). Returned as (row, value) pairs of column e's off-diagonal entries.
  std::vector<std::pair<int, double>> ShearSlopes(const Eigen::VectorXd& u) const;
  int cd0_index() const { return i_cd0_; }
  const mcmc::Bijection& transform(int i) const { return transforms_[i]; }
  int e_index() const { return i_cd0_ + 1; }

 private:
  bool GenericCost(const double* x, double* cost, double* grad) const;
  const SteModel& model_;
  int i_cd0_ = -1;
  std::vector<int> shear_params_;
  ShearPaths shear_paths_;
  std::vector<mcmc::Bijection> transforms_;
  std::unique_ptr<KinematicFusedGradient> fused_;  // null: the generic program path
  std::vector<int> terms_;  // generic path: the posterior's terms (not kMapOnly); empty: all
};

}  // namespace ste::model
