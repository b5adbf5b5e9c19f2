// The physics of one time step, written once as templates on the scalar: the
// air and thrust (eq. 10, 14), the energy balance and the polar (eq. 11-13),
// and the kinematic model's step on a latent trajectory. Every consumer of a
// kinematic step evaluates it through EvaluateKinematicStep: the Ceres
// functors (residuals.h, effect_residuals.h), the sampler's fused gradient
// (kinematic_gradient.h) and the per-step output (SteModel::Steps), so the
// per-step table is the residual that was fitted.
#pragma once

#include <ceres/jet.h>

#include <cmath>

#include "ste/physics/atmosphere.h"
#include "ste/physics/drag_polar.h"
#include "ste/physics/thrust.h"

namespace ste::model {

// Which thrust a step's energy balance takes. kMaxClimb: the Bartel-Young
// maximum-climb thrust (eq. 10), the climbs. kIdle: the idle thrust of an idle
// descent, a fraction of the take-off formula (TurbofanThrust::DescentIdleAt);
// the descent's thrust level multiplies it, as the climb's multiplies T_max.
enum class ThrustRegime { kMaxClimb, kIdle };

// Aircraft constants one step needs.
struct AeroContext {
  ThrustRegime regime = ThrustRegime::kMaxClimb;
  double wing_area_m2 = 0.0;
  double aspect_ratio = 0.0;
  physics::TurbofanThrust thrust;
  // A thrust level held fixed (ModelOptions::thrust_level with log_sd 0):
  // T = thrust_scale T_max. A sampled level is a parameter instead.
  double thrust_scale = 1.0;
};

// The quantities of one step of the energy balance (paper eq. 9-13).
template <typename T>
struct StepAero {
  T thrust_N, qs_N, cl, cd_energy, cd_polar;
  T delta_cd() const { return cd_energy - cd_polar; }
};

// The air and the thrust at one step: the costly part of a step (pressure,
// CAS, the thrust model's exponentials), a function of (V, VS, tau, h) only.
template <typename T>
struct StepAir {
  T rho, qs_N, thrust_N;
};

template <typename T>
StepAir<T> EvaluateAirDirect(const AeroContext& ctx, const T& tas_mps, const T& vs_mps, const T& tau_K,
                             const T& h_m) {
  StepAir<T> a;
  const T p = physics::IsaAtmosphere::Pressure(h_m);
  a.rho = p / (T(physics::kGasConstantAir) * tau_K);  // eq. 14 with the latent temperature
  a.qs_N = physics::DynamicPressureArea(a.rho, tas_mps, ctx.wing_area_m2);
  a.thrust_N = (ctx.regime == ThrustRegime::kIdle ? ctx.thrust.DescentIdleAt(tas_mps, p)
                                                   : ctx.thrust.ClimbAt(tas_mps, h_m, vs_mps, p, a.rho, tau_K)) *
               ctx.thrust_scale;  // eq. 10
  return a;
}

template <typename T>
StepAir<T> EvaluateAir(const AeroContext& ctx, const T& tas_mps, const T& vs_mps, const T& tau_K, const T& h_m) {
  return EvaluateAirDirect(ctx, tas_mps, vs_mps, tau_K, h_m);
}

// The same for autodiff scalars of any width N: the air is differentiated with
// respect to its four inputs only (Jets of width 4) and the result carried to
// the N parameters by the chain rule. A drag term has 9 parameters, so this
// does the long thrust computation at less than half the width.
template <int N>
StepAir<ceres::Jet<double, N>> EvaluateAir(const AeroContext& ctx, const ceres::Jet<double, N>& tas_mps,
                                           const ceres::Jet<double, N>& vs_mps, const ceres::Jet<double, N>& tau_K,
                                           const ceres::Jet<double, N>& h_m) {
  using J4 = ceres::Jet<double, 4>;
  using JN = ceres::Jet<double, N>;
  if constexpr (N <= 4) return EvaluateAirDirect(ctx, tas_mps, vs_mps, tau_K, h_m);
  const StepAir<J4> a =
      EvaluateAirDirect(ctx, J4(tas_mps.a, 0), J4(vs_mps.a, 1), J4(tau_K.a, 2), J4(h_m.a, 3));
  auto lift = [&](const J4& q) {
    JN r;
    r.a = q.a;
    r.v = q.v[0] * tas_mps.v + q.v[1] * vs_mps.v + q.v[2] * tau_K.v + q.v[3] * h_m.v;
    return r;
  };
  return {lift(a.rho), lift(a.qs_N), lift(a.thrust_N)};
}

// Evaluates eq. 10-13 at one step. tau_K is the static air temperature, h_m the
// pressure altitude; the thrust model sees the deviation tau - T_isa(h). vs_mps is
// the climb rate of the energy balance (eq. 11). The flight-path angle enters the
// lift (eq. 12) through n_cos_gamma = n cos(gamma) only, the lift per weight
// (load factor n = 1 / cos(roll), 1 wings level).
// thrust_level multiplies the thrust (a sampled ThrustLevel; 1 otherwise).
template <typename T>
StepAero<T> EvaluateStepCosGamma(const AeroContext& ctx, const T& cd0, const T& oswald_e, const T& mass_kg,
                                 const T& tas_mps, const T& accel_mps2, const T& vs_mps, const T& tau_K,
                                 const T& h_m, const T& n_cos_gamma, const T& thrust_level = T(1.0)) {
  const StepAir<T> air = EvaluateAir(ctx, tas_mps, vs_mps, tau_K, h_m);
  StepAero<T> s;
  s.qs_N = air.qs_N;
  s.thrust_N = air.thrust_N * thrust_level;
  s.cd_energy = physics::EnergyDragCoefficient(s.thrust_N, mass_kg, accel_mps2, vs_mps, tas_mps, s.qs_N);  // eq. 11
  s.cl = physics::LiftCoefficientFromCos(mass_kg, n_cos_gamma, s.qs_N);                  // eq. 12
  const T k = physics::InducedDragFactor(oswald_e, ctx.aspect_ratio);                     // eq. 5
  s.cd_polar = physics::PolarDragCoefficient(cd0, k, s.cl);                              // eq. 13
  return s;
}

template <typename T>
StepAero<T> EvaluateStep(const AeroContext& ctx, const T& cd0, const T& oswald_e, const T& mass_kg,
                         const T& tas_mps, const T& accel_mps2, const T& vs_mps, const T& tau_K, const T& h_m,
                         const T& gamma_rad, const T& thrust_level = T(1.0)) {
  using std::cos;
  return EvaluateStepCosGamma(ctx, cd0, oswald_e, mass_kg, tas_mps, accel_mps2, vs_mps, tau_K, h_m,
                              T(cos(gamma_rad)), thrust_level);
}

template <typename T>
bool IsPlausibleState(const T& tas_mps, const T& tau_K, const T& h_m) {
  // Outside these the physics is undefined (negative speed or temperature,
  // altitude beyond the 20 km atmosphere); the evaluation fails instead of clamping.
  return tas_mps > T(1.0) && tau_K > T(100.0) && h_m > T(-2000.0) && h_m < T(20000.0);
}

// A path steeper than this (|gamma| > 44 deg) is not a climb or a descent of a
// transport aircraft: a latent trajectory there has left the physics, and the
// step declines to be evaluated.
inline constexpr double kMaxSinGamma = 0.7;

// The data of one kinematic step that are not parameters.
struct KinematicStepData {
  double tau_obs_K = -1.0;       // observed static temperature [K]; <= 0: none, ISA(h) + dT_K is used
  double dT_K = 0.0;             // ISA deviation assumed where no temperature was observed [K]
  double burned_kg = 0.0;        // fuel burned since the flight's first step, at fuel factor 1 [kg]
  double wind_accel_mps2 = 0.0;  // dW/dt of the along-track wind: the energy balance takes dV/dt + dW/dt
  double load_factor = 1.0;      // n = 1 / cos(roll): the lift is n m g cos(gamma)
};

// What candidate effects (ModelOptions::effects) change in a step. The
// defaults change nothing, exactly: they enter as x * 1 and x + 0, so a step
// without effects is bit for bit the plain model.
template <typename T>
struct StepModifiers {
  T thrust_factor = T(1.0);  // a derate: T = thrust_factor thrust_level T_max
  T thrust_level = T(1.0);   // a sampled thrust level (ThrustLevel); a fixed one is AeroContext::thrust_scale
  T delta_t_K = T(0.0);      // ISA deviation added to dT_K where no temperature was observed [K]
  T fuel_factor = T(1.0);    // the step's mass is the flight's less fuel_factor burned_kg
};

// A step's quantities as the energy balance sees them.
template <typename T>
struct KinematicStep {
  T tau_K, climb_mps, sin_gamma, mass_kg;  // temperature, geometric climb rate, sin(path angle), mass
  StepAero<T> aero;                        // thrust, q S, C_L, C_D of the energy balance and of the polar
};

// The polar's C_D0 as it is, for a step without a drag effect. A drag effect
// (flaps, wave drag) passes its own callable: (cd0, h, V, tau) -> the C_D0 of the step.
struct UnshiftedCd0 {
  template <typename T>
  T operator()(const T& cd0, const T& /*h_m*/, const T& /*tas_mps*/, const T& /*tau_K*/) const {
    return cd0;
  }
};

// The kinematic model at one step (paper eq. 9-15 on the latent trajectory):
// h_m is the latent pressure altitude and tas_mps the true airspeed; vs_mps and
// accel_mps2 their rates (central differences of the trajectory in the model).
// The energy balance and the path angle take the geometric climb rate
// (GeometricClimbRate: exactly the pressure-altitude rate in standard air).
// False where the physics cannot be evaluated (IsPlausibleState, |sin gamma| >=
// kMaxSinGamma); `out` is then unspecified.
template <typename T, typename Cd0OfStep = UnshiftedCd0>
bool EvaluateKinematicStep(const AeroContext& ctx, const KinematicStepData& d, const T& cd0, const T& oswald_e,
                           const T& flight_mass_kg, const T& h_m, const T& tas_mps, const T& vs_mps,
                           const T& accel_mps2, const StepModifiers<T>& mod, KinematicStep<T>* out,
                           const Cd0OfStep& cd0_of_step = {}) {
  KinematicStep<T>& s = *out;
  s.tau_K = d.tau_obs_K > 0 ? T(d.tau_obs_K) : physics::IsaAtmosphere::Temperature(h_m, T(d.dT_K)) + mod.delta_t_K;
  if (!IsPlausibleState(tas_mps, s.tau_K, h_m)) return false;
  s.climb_mps = physics::GeometricClimbRate(vs_mps, s.tau_K, h_m);
  s.sin_gamma = s.climb_mps / tas_mps;
  if (!(s.sin_gamma < T(kMaxSinGamma) && s.sin_gamma > T(-kMaxSinGamma))) return false;
  s.mass_kg = flight_mass_kg - mod.fuel_factor * T(d.burned_kg);
  const StepAir<T> air = EvaluateAir(ctx, tas_mps, s.climb_mps, s.tau_K, h_m);
  StepAero<T>& a = s.aero;
  a.qs_N = air.qs_N;
  a.thrust_N = air.thrust_N * mod.thrust_factor * mod.thrust_level;  // eq. 10
  a.cd_energy = physics::EnergyDragCoefficient(a.thrust_N, s.mass_kg, accel_mps2 + T(d.wind_accel_mps2),
                                               s.climb_mps, tas_mps, a.qs_N);  // eq. 11
  a.cl = physics::LiftCoefficientFromCos(s.mass_kg, T(d.load_factor) * physics::CosFromSin(s.sin_gamma),
                                         a.qs_N);  // eq. 12
  const T k = physics::InducedDragFactor(oswald_e, ctx.aspect_ratio);  // eq. 5
  a.cd_polar = physics::PolarDragCoefficient(cd0_of_step(cd0, h_m, tas_mps, s.tau_K), k, a.cl);  // eq. 13
  return true;
}

}  // namespace ste::model
