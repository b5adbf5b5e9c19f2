// No-U-Turn sampler with multinomial trajectory sampling (Betancourt 2017,
// "A Conceptual Introduction to Hamiltonian Monte Carlo", App. A), following the
// algorithm of stan-dev/stan src/stan/mcmc/hmc/nuts/base_nuts.hpp:
//  - the trajectory doubles forward or backward at random up to max_depth;
//  - the state is drawn multinomially: uniformly within a new sub-tree and with
//    the biased progressive rule min(1, w_new / w_old) at the top level;
//  - generalised no-U-turn criterion on p_sharp = M^{-1} p and the summed
//    momentum rho, including the extra checks across merged sub-trees;
//  - a leapfrog whose energy error H - H0 exceeds max_energy_error (1000), or whose
//    log density/gradient is not finite, is a divergence and ends the trajectory.
// Euclidean metric, diagonal (default) or dense. With adaptation engaged, each
// transition also updates the step size (dual averaging) and the inverse metric
// (windowed variance), as Stan's adapt_diag_e_nuts / adapt_dense_e_nuts.
// All vectors are allocated at construction: no allocation while building trees.
//
// Integrators (NutsOptions::integrator):
//  - kLeapfrog: the usual kick-drift-kick of the Hamiltonian -log p(q) + p'M^{-1}p/2.
//  - kGaussianSplit: split HMC (Shahbaba, Lan, Johnson & Neal 2014, "Split
//    Hamiltonian Monte Carlo", Sec. 3): the Hamiltonian is split into a Gaussian
//    part H0 = (q - mu)' S^{-1} (q - mu)/2 + p' S p/2, S = the diagonal inverse
//    metric, whose flow is an exact rotation by the step size in the coordinates
//    (q - mu)/sqrt(S), sqrt(S) p, and the remainder R(q) = -log p(q) - the Gaussian,
//    whose gradient gives the two half kicks. The composition is symplectic and
//    reversible, and the trajectory's states are weighted with the exact H, so the
//    stationary distribution is unchanged; what changes is the step size: it is
//    limited by the curvature of R, not of -log p, so on a posterior close to the
//    reference Gaussian a trajectory crosses it in a few steps. mu is 0 and S = I
//    until the first metric window ends (on a Laplace-whitened target that is the
//    Laplace approximation); each window then sets mu and S to the window's mean and
//    regularised variance (unless adapt_metric is off: on a Laplace-whitened target
//    the identity is the better reference, since the windows' sampling noise in
//    hundreds of coordinates is itself a mismatch the kicks must absorb). The step size is capped at max_split_step_size (rad):
//    the rotation is periodic, and beyond about pi/2 a longer step gains nothing.
//    Diagonal metric only.
//
// Example:
//   ste::mcmc::NutsOptions opts;  opts.dense_metric = true;
//   ste::mcmc::NutsSampler nuts(density, opts);
//   (see sampler.h for the transition loop)
#pragma once

#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ste/mcmc/adaptation.h"
#include "ste/mcmc/sampler.h"

namespace ste::mcmc {

struct NutsOptions {
  enum Integrator { kLeapfrog, kGaussianSplit };
  int max_depth = 10;
  Integrator integrator = kLeapfrog;
  double max_split_step_size = 1.0;  // rad, kGaussianSplit only
  // Learn the diagonal (or dense) inverse metric in Stan's windows during
  // warm-up. Off: the metric (and kGaussianSplit's reference) stays at what it
  // was set to, identity by default; only the step size adapts.
  bool adapt_metric = true;
  // kGaussianSplit with adapt_metric: if > 1, a window's mean and variance
  // replace the initial reference (mu, S at EngageAdaptation) only in the
  // coordinates where they differ from it by more than this factor in variance
  // or one sd in mean, and the step size restarts only if one did. On a
  // Laplace-whitened target most coordinates are N(0, 1), and a window's
  // sampling noise (the short windows early in warm-up estimate a variance of
  // 1 far from 1) would be a mismatch of its own; the few that are not (a C_D0
  // piled against 0, many sd off in mean and variance) take the window's
  // values. 0: every window as is.
  double reference_tolerance = 0.0;
  double max_energy_error = 1000.0;
  bool dense_metric = false;
  double initial_step_size = 1.0;
  AdaptationOptions adaptation;
};

class NutsSampler : public Sampler {
 public:
  // @throw std::invalid_argument if density.Dimension() < 1 or max_depth < 1 or
  //        initial_step_size is not positive, or kGaussianSplit is asked with a
  //        dense metric or a non-positive max_split_step_size.
  NutsSampler(const LogDensity& density, const NutsOptions& options);

  void Transition(Draw& draw, Rng& rng) override;

  std::vector<std::string> StatNames() const override;
  std::vector<double> Stats() const override;

  void EngageAdaptation(int num_warmup, const Draw& init, Rng& rng) override;
  void DisengageAdaptation() override;
  AdaptationInfo Adaptation() const override;

  bool LastDivergent() const override { return divergent_; }
  bool LastHitMaxDepth() const override { return depth_ >= options_.max_depth; }

  double step_size() const { return step_size_; }
  void set_step_size(double step_size) { step_size_ = step_size; }
  // @throw std::invalid_argument on a size mismatch or non-positive entries.
  void SetInverseMetricDiag(const Eigen::VectorXd& inv_metric);
  // @throw std::invalid_argument on a size mismatch or a matrix that is not SPD.
  void SetInverseMetricDense(const Eigen::MatrixXd& inv_metric);

  // Stan's step-size heuristic: doubles or halves the step size until the
  // acceptance of one leapfrog from `at` crosses 0.8. Returns false (keeping
  // the last value) if the step size runs away (> 1e7) or underflows.
  bool InitStepSize(const Draw& at, Rng& rng);

 private:
  struct PhasePoint {
    Eigen::VectorXd q, p, grad;
    double log_density = -INFINITY;
  };
  struct TreeWork {  // locals of one recursion level of BuildTree
    PhasePoint z_propose_final;
    Eigen::VectorXd p_init_end, p_sharp_init_end, rho_init;
    Eigen::VectorXd p_final_beg, p_sharp_final_beg, rho_final, rho_extended;
  };

  void ResizePoint(PhasePoint* z) const;
  void SampleMomentum(PhasePoint* z, Rng& rng);
  void PSharp(const Eigen::VectorXd& p, Eigen::VectorXd* p_sharp) const;
  double Hamiltonian(const PhasePoint& z);
  void Leapfrog(PhasePoint* z, double epsilon);
  void SplitStep(PhasePoint* z, double epsilon);
  void Integrate(PhasePoint* z, double epsilon) {
    if (options_.integrator == NutsOptions::kGaussianSplit) SplitStep(z, epsilon); else Leapfrog(z, epsilon);
  }
  double CapStepSize(double step_size) const;
  bool Criterion(const Eigen::VectorXd& p_sharp_minus, const Eigen::VectorXd& p_sharp_plus,
                 const Eigen::VectorXd& rho) const;
  bool BuildTree(int depth, PhasePoint* z_propose, Eigen::VectorXd* p_sharp_beg, Eigen::VectorXd* p_sharp_end,
                 Eigen::VectorXd* rho, Eigen::VectorXd* p_beg, Eigen::VectorXd* p_end, double H0, double sign,
                 int* n_leapfrog, double* log_sum_weight, double* sum_metro_prob, Rng& rng);

  const LogDensity& density_;
  NutsOptions options_;
  int dim_;
  double step_size_;
  Eigen::VectorXd inv_metric_diag_;
  Eigen::VectorXd inv_metric_sqrt_diag_;  // 1 / sqrt for momentum draws
  Eigen::VectorXd reference_mean_;        // kGaussianSplit's mu
  double split_epsilon_ = NAN, split_cos_ = NAN, split_sin_ = NAN;  // rotation of the last step size
  Eigen::VectorXd initial_reference_var_, initial_reference_mean_, window_var_, window_mean_;
  Eigen::MatrixXd inv_metric_dense_;
  Eigen::LLT<Eigen::MatrixXd> inv_metric_llt_;

  // Work space (allocated once).
  PhasePoint z_, z_fwd_, z_bck_, z_sample_, z_propose_, z_init_;
  Eigen::VectorXd p_fwd_fwd_, p_sharp_fwd_fwd_, p_fwd_bck_, p_sharp_fwd_bck_;
  Eigen::VectorXd p_bck_fwd_, p_sharp_bck_fwd_, p_bck_bck_, p_sharp_bck_bck_;
  Eigen::VectorXd rho_, rho_fwd_, rho_bck_, rho_extended_, tmp_;
  std::vector<TreeWork> work_;

  // Statistics of the last transition.
  double accept_stat_ = 0.0;
  int depth_ = 0;
  int n_leapfrog_ = 0;
  bool divergent_ = false;
  double energy_ = 0.0;
  double last_step_size_ = 0.0;

  // Adaptation.
  bool adapting_ = false;
  StepSizeAdaptation step_adaptation_;
  VarianceAdaptation var_adaptation_;
  CovarianceAdaptation covar_adaptation_;
};

}  // namespace ste::mcmc
