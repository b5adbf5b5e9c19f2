// Residual functors of the STE model, one per time step (Ceres idiom: fixed
// data as double members, templated operator() with parameter blocks first and
// the residual last, `false` where the physics cannot be evaluated).
//
// All residuals are whitened: the negative log density of the model is
// 0.5 * sum(r^2) + const, so the same functors serve the Ceres MAP and the
// sampler's log density (through ceres::CostFunction::Evaluate).
#pragma once

#include <ceres/ceres.h>

#include <cmath>
#include <vector>

#include "ste/model/step.h"

namespace ste::model {

// Paper model, eq. 15: Delta C_D at one step, whitened by sigma_cd.
// Blocks: {cd0, e}, {mass_kg}, {V, a, VS, tau, h, gamma} (the step's latent states).
class PaperDragResidual {
 public:
  PaperDragResidual(const AeroContext& ctx, double sigma_cd) : ctx_(ctx), inv_sigma_(1.0 / sigma_cd) {}
  template <typename T>
  bool operator()(const T* const polar, const T* const mass, const T* const x, T* residual) const {
    if (!IsPlausibleState(x[0], x[3], x[4])) return false;
    const StepAero<T> s = EvaluateStep(ctx_, polar[0], polar[1], mass[0], x[0], x[1], x[2], x[3], x[4], x[5]);
    residual[0] = s.delta_cd() * T(inv_sigma_);
    return true;
  }
  static ceres::CostFunction* Create(const AeroContext& ctx, double sigma_cd) {
    return new ceres::AutoDiffCostFunction<PaperDragResidual, 1, 2, 1, 6>(new PaperDragResidual(ctx, sigma_cd));
  }

 private:
  AeroContext ctx_;
  double inv_sigma_;
};

// The paper's model with z_t = Delta C_D_t / sigma_cd sampled in place of a_t
// (an exact change of variables; Delta C_D is linear in a). Given z, the
// acceleration follows from the energy balance,
//   a(z) = (T - m g VS / V - q S (C_D* + sigma_cd z)) / m,
// and the density gains log N(a(z) | a_obs, sigma_a) (this term) and the
// Jacobian |da/dz| = q S sigma_cd / m (PaperDeltaLogJacobian).
// Blocks: {cd0, e}, {mass_kg}, {V, z, VS, tau, h, gamma}.
class PaperDeltaAcceleration {
 public:
  PaperDeltaAcceleration(const AeroContext& ctx, double sigma_cd, double accel_obs, double sigma_a)
      : ctx_(ctx), sigma_cd_(sigma_cd), accel_obs_(accel_obs), inv_sigma_a_(1.0 / sigma_a) {}
  template <typename T>
  static bool Acceleration(const AeroContext& ctx, double sigma_cd, const T* polar, const T* mass, const T* x,
                           T* accel, T* qs) {
    if (!IsPlausibleState(x[0], x[3], x[4])) return false;
    // Evaluate with a = 0, then solve the linear equation for a.
    const StepAero<T> s0 = EvaluateStep(ctx, polar[0], polar[1], mass[0], x[0], T(0.0), x[2], x[3], x[4], x[5]);
    // Delta(a) = Delta(0) - m a / (q S)  =>  a = (Delta(0) - sigma z) q S / m.
    *accel = (s0.delta_cd() - T(sigma_cd) * x[1]) * s0.qs_N / mass[0];
    *qs = s0.qs_N;
    return true;
  }
  template <typename T>
  bool operator()(const T* const polar, const T* const mass, const T* const x, T* residual) const {
    T a, qs;
    if (!Acceleration(ctx_, sigma_cd_, polar, mass, x, &a, &qs)) return false;
    residual[0] = (a - T(accel_obs_)) * T(inv_sigma_a_);
    return true;
  }
  static ceres::CostFunction* Create(const AeroContext& ctx, double sigma_cd, double accel_obs, double sigma_a) {
    return new ceres::AutoDiffCostFunction<PaperDeltaAcceleration, 1, 2, 1, 6>(
        new PaperDeltaAcceleration(ctx, sigma_cd, accel_obs, sigma_a));
  }

 private:
  AeroContext ctx_;
  double sigma_cd_, accel_obs_, inv_sigma_a_;
};

// The negative log-Jacobian -log|da/dz| = -(log(q S) - log m) + const of the
// change of variables above (a log term: added to the cost as is).
// Blocks: {mass_kg}, {V, z, VS, tau, h, gamma}.
class PaperDeltaLogJacobian {
 public:
  explicit PaperDeltaLogJacobian(double wing_area_m2) : wing_area_m2_(wing_area_m2) {}
  template <typename T>
  bool operator()(const T* const mass, const T* const x, T* residual) const {
    using std::log;
    if (!IsPlausibleState(x[0], x[3], x[4])) return false;
    const T rho = physics::IsaAtmosphere::Pressure(x[4]) / (T(physics::kGasConstantAir) * x[3]);
    const T qs = physics::DynamicPressureArea(rho, x[0], wing_area_m2_);
    residual[0] = -(log(qs) - log(mass[0]));
    return true;
  }
  static ceres::CostFunction* Create(double wing_area_m2) {
    return new ceres::AutoDiffCostFunction<PaperDeltaLogJacobian, 1, 1, 6>(new PaperDeltaLogJacobian(wing_area_m2));
  }

 private:
  double wing_area_m2_;
};

// Kinematic model: Delta C_D at interior step t of a latent trajectory
// (EvaluateKinematicStep, step.h). Blocks: {cd0, e}, {mass_kg}, {h, V} at t-1,
// t, t+1. Vertical speed and acceleration are central differences.
// The step's mass is mass - burned_kg (fuel burned since the flight's start).
// tau_obs_K < 0 means "no temperature observed": ISA(h) + dT is used.
// wind_accel_mps2 is the along-track wind's rate dW/dt at the step (from the
// data, FlightSeries::wind_accel_mps2; 0 without), load_factor n = 1 / cos(roll)
// from a recorded roll angle (FlightSeries::load_factor; 1 without).
class KinematicDragResidual {
 public:
  KinematicDragResidual(const AeroContext& ctx, double sigma_cd, double dt_s, double burned_kg, double tau_obs_K,
                        double dT_K, double wind_accel_mps2 = 0.0, double load_factor = 1.0)
      : ctx_(ctx), inv_sigma_(1.0 / sigma_cd), inv_2dt_(0.5 / dt_s),
        data_{tau_obs_K, dT_K, burned_kg, wind_accel_mps2, load_factor} {}
  template <typename T>
  bool operator()(const T* const polar, const T* const mass, const T* const prev, const T* const cur,
                  const T* const next, T* residual) const {
    const T vs = (next[0] - prev[0]) * T(inv_2dt_);
    const T accel = (next[1] - prev[1]) * T(inv_2dt_);
    return Residual(polar[0], polar[1], mass[0], cur[0], cur[1], vs, accel, T(1.0), residual);
  }
  // The residual as a function of the step's quantities (C_D0, e, flight
  // mass, h, V, VS, a, thrust level); the fused gradient (kinematic_gradient.h)
  // and KinematicLevelDragResidual call it too.
  template <typename T>
  bool Residual(const T& cd0, const T& oswald_e, const T& flight_mass, const T& h, const T& v, const T& vs,
                const T& accel, const T& thrust_level, T* residual) const {
    StepModifiers<T> mod;
    mod.thrust_level = thrust_level;
    KinematicStep<T> s;
    if (!EvaluateKinematicStep(ctx_, data_, cd0, oswald_e, flight_mass, h, v, vs, accel, mod, &s)) return false;
    residual[0] = s.aero.delta_cd() * T(inv_sigma_);
    return true;
  }
  double inv_2dt() const { return inv_2dt_; }
  static ceres::CostFunction* Create(const AeroContext& ctx, double sigma_cd, double dt_s, double burned_kg,
                                     double tau_obs_K, double dT_K, double wind_accel_mps2 = 0.0,
                                     double load_factor = 1.0) {
    return new ceres::AutoDiffCostFunction<KinematicDragResidual, 1, 2, 1, 2, 2, 2>(
        new KinematicDragResidual(ctx, sigma_cd, dt_s, burned_kg, tau_obs_K, dT_K, wind_accel_mps2, load_factor));
  }

 private:
  AeroContext ctx_;
  double inv_sigma_, inv_2dt_;
  KinematicStepData data_;
};

// KinematicDragResidual with a sampled thrust level f (T = f T_max).
// Blocks: {cd0, e}, {mass_kg}, {h, V} at t-1, t, t+1, {f}.
class KinematicLevelDragResidual {
 public:
  explicit KinematicLevelDragResidual(const KinematicDragResidual& base) : base_(base) {}
  template <typename T>
  bool operator()(const T* const polar, const T* const mass, const T* const prev, const T* const cur,
                  const T* const next, const T* const level, T* residual) const {
    const T vs = (next[0] - prev[0]) * T(base_.inv_2dt());
    const T accel = (next[1] - prev[1]) * T(base_.inv_2dt());
    return base_.Residual(polar[0], polar[1], mass[0], cur[0], cur[1], vs, accel, level[0], residual);
  }
  static ceres::CostFunction* Create(const AeroContext& ctx, double sigma_cd, double dt_s, double burned_kg,
                                     double tau_obs_K, double dT_K, double wind_accel_mps2 = 0.0,
                                     double load_factor = 1.0) {
    return new ceres::AutoDiffCostFunction<KinematicLevelDragResidual, 1, 2, 1, 2, 2, 2, 1>(new KinematicLevelDragResidual(
        KinematicDragResidual(ctx, sigma_cd, dt_s, burned_kg, tau_obs_K, dT_K, wind_accel_mps2, load_factor)));
  }

 private:
  KinematicDragResidual base_;
};

// A log-normal prior on a positive scalar: log f ~ Normal(mu, sigma) as a
// density in f. -log p(f) = (log f - mu)^2 / (2 sigma^2) + log f + const
//                        = (log f - (mu - sigma^2))^2 / (2 sigma^2) + const,
// so one whitened residual r = (log f - mu + sigma^2) / sigma carries it
// exactly, Jacobian included. Blocks: {f}.
class LogNormalPrior {
 public:
  LogNormalPrior(double log_mean, double log_sd) : centre_(log_mean - log_sd * log_sd), inv_sd_(1.0 / log_sd) {}
  template <typename T>
  bool operator()(const T* const f, T* residual) const {
    using std::log;
    if (!(f[0] > T(0.0))) return false;
    residual[0] = (log(f[0]) - T(centre_)) * T(inv_sd_);
    return true;
  }
  static ceres::CostFunction* Create(double log_mean, double log_sd) {
    return new ceres::AutoDiffCostFunction<LogNormalPrior, 1, 1>(new LogNormalPrior(log_mean, log_sd));
  }

 private:
  double centre_, inv_sd_;
};

// Independent Normal terms on the elements of one block: r_i = (x_i - mu_i) / sigma_i.
// Elements with sigma_i <= 0 are skipped (residual 0). Serves the paper's
// observation priors (eq. 16), C_D0 and mass priors (eq. 17), and the
// kinematic model's altitude and speed observations.
template <int N>
class NormalPrior {
 public:
  NormalPrior(const double* mean, const double* sigma) {
    for (int i = 0; i < N; ++i) {
      mean_[i] = mean[i];
      inv_sigma_[i] = sigma[i] > 0 ? 1.0 / sigma[i] : 0.0;
    }
  }
  template <typename T>
  bool operator()(const T* const x, T* residual) const {
    for (int i = 0; i < N; ++i) residual[i] = (x[i] - T(mean_[i])) * T(inv_sigma_[i]);
    return true;
  }
  static ceres::CostFunction* Create(const double* mean, const double* sigma) {
    return new ceres::AutoDiffCostFunction<NormalPrior<N>, N, N>(new NormalPrior<N>(mean, sigma));
  }

 private:
  double mean_[N], inv_sigma_[N];
};

// Tied per-step mass: m_t ~ Normal(m_f - burned_t, sigma_within), i.e.
// r = (m_t - (m_f - burned_t)) / sigma_within. Blocks: {m_f}, {m_t}.
class TiedMassResidual {
 public:
  TiedMassResidual(double burned_kg, double sigma_kg) : burned_kg_(burned_kg), inv_sigma_(1.0 / sigma_kg) {}
  template <typename T>
  bool operator()(const T* const flight_mass, const T* const step_mass, T* residual) const {
    residual[0] = (step_mass[0] - (flight_mass[0] - T(burned_kg_))) * T(inv_sigma_);
    return true;
  }
  static ceres::CostFunction* Create(double burned_kg, double sigma_kg) {
    return new ceres::AutoDiffCostFunction<TiedMassResidual, 1, 1, 1>(new TiedMassResidual(burned_kg, sigma_kg));
  }

 private:
  double burned_kg_, inv_sigma_;
};

// Kinematic model: the observed vertical rate against the central difference
// of latent altitude. Blocks: {h, V} at t-1 and t+1.
class VerticalRateObservation {
 public:
  VerticalRateObservation(double vs_obs_mps, double sigma_mps, double dt_s)
      : vs_obs_(vs_obs_mps), inv_sigma_(1.0 / sigma_mps), inv_2dt_(0.5 / dt_s) {}
  template <typename T>
  bool operator()(const T* const prev, const T* const next, T* residual) const {
    residual[0] = ((next[0] - prev[0]) * T(inv_2dt_) - T(vs_obs_)) * T(inv_sigma_);
    return true;
  }
  static ceres::CostFunction* Create(double vs_obs_mps, double sigma_mps, double dt_s) {
    return new ceres::AutoDiffCostFunction<VerticalRateObservation, 1, 2, 2>(
        new VerticalRateObservation(vs_obs_mps, sigma_mps, dt_s));
  }

 private:
  double vs_obs_, inv_sigma_, inv_2dt_;
};

// Kinematic model smoothness: the change of the first derivatives of h and V
// between consecutive half steps is a random walk,
//   (x_{t+1} - 2 x_t + x_{t-1}) / dt ~ Normal(0, sd^2 dt)   (x = h, V).
// Blocks: {h, V} at t-1, t, t+1.
class TrajectorySmoothness {
 public:
  TrajectorySmoothness(double dt_s, double vaccel_sd, double accel_sd) {
    const double sqrt_dt = std::sqrt(dt_s);
    w_h_ = 1.0 / (dt_s * vaccel_sd * sqrt_dt);
    w_v_ = 1.0 / (dt_s * accel_sd * sqrt_dt);
  }
  template <typename T>
  bool operator()(const T* const prev, const T* const cur, const T* const next, T* residual) const {
    residual[0] = (next[0] - T(2.0) * cur[0] + prev[0]) * T(w_h_);
    residual[1] = (next[1] - T(2.0) * cur[1] + prev[1]) * T(w_v_);
    return true;
  }
  static ceres::CostFunction* Create(double dt_s, double vaccel_sd, double accel_sd) {
    return new ceres::AutoDiffCostFunction<TrajectorySmoothness, 2, 2, 2, 2>(
        new TrajectorySmoothness(dt_s, vaccel_sd, accel_sd));
  }

 private:
  double w_h_, w_v_;
};

}  // namespace ste::model
