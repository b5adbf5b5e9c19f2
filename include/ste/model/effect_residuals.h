// Residuals of the kinematic model extended by candidate unmodelled effects
// (ModelOptions::effects): the Delta C_D term with optional effect parameters,
// and the groundspeed observation with an along-track wind. Same physics
// functions as residuals.h; with no effect switched on the drag residual equals
// KinematicDragResidual (tested).
#pragma once

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include <cmath>
#include <limits>

#include "ste/model/residuals.h"

namespace ste::model {

// Priors of the effect parameters (Normal(mean, sd) within [lower, upper]):
// one table for the model builder and for reports of how far a parameter moved.
struct EffectPrior {
  const char* name;
  double mean, sd, lower, upper;
};
inline constexpr EffectPrior kThrustFactorPrior{"thrust_factor", 1.0, 0.1, 0.5, 1.3};
inline constexpr double kNoBound = std::numeric_limits<double>::infinity();
inline constexpr EffectPrior kFlapDcd0Prior{"flap_dcd0", 0.0, 0.05, 0.0, kNoBound};
inline constexpr EffectPrior kFuelFactorPrior{"fuel_factor", 1.0, 1.0, 0.0, 5.0};
inline constexpr EffectPrior kCriticalMachPrior{"critical_mach", 0.75, 0.05, 0.3, 1.0};
inline constexpr EffectPrior kDeltaTPrior{"dT_K", 0.0, 10.0, -40.0, 40.0};
inline constexpr EffectPrior kWindPrior{"wind_mps", 0.0, 15.0, -kNoBound, kNoBound};  // w0 and w1

// Where the optional effect blocks sit in the residual's block list (-1: absent).
// Blocks 0-4 are {cd0, e}, {mass}, {h, V} at t-1, t, t+1, as in KinematicDragResidual.
struct EffectSlots {
  int thrust_factor = -1;  // shared {f}: T = f T_max
  int flap_dcd0 = -1;      // shared {dC_D0} below the flap altitude
  int fuel_factor = -1;    // shared {c}: mass = m_f - c burned_icao
  int critical_mach = -1;  // shared {M_cr}: wave drag 20 (M - M_cr)^4 above it
  int delta_t = -1;        // per flight {dT} [K]
  int thrust_level = -1;   // shared {f} of a sampled ThrustLevel: T = f T_max (times the derate factor)
  int count() const {
    return (thrust_factor >= 0) + (flap_dcd0 >= 0) + (fuel_factor >= 0) + (critical_mach >= 0) + (delta_t >= 0) +
           (thrust_level >= 0);
  }
};

struct EffectStepData {
  double load_factor = 1.0;    // from a recorded roll angle, else from the track rate (bank effect), else 1
  double burned_icao_kg = 0;   // ICAO-flow fuel burned since the start
  double fixed_fuel_factor = 1;  // used without the fuel effect: 1 (fuel burn on) or 0
  double flap_alt_m = 1219.2;
  double wind_accel_mps2 = 0;  // dW/dt of the along-track wind (KinematicDragResidual)
};

class KinematicEffectDragResidual {
 public:
  KinematicEffectDragResidual(const AeroContext& ctx, double sigma_cd, double dt_s, double tau_obs_K, double dT_K,
                              const EffectSlots& slots, const EffectStepData& data)
      : ctx_(ctx), inv_sigma_(1.0 / sigma_cd), inv_2dt_(0.5 / dt_s), tau_obs_K_(tau_obs_K), dT_K_(dT_K),
        slots_(slots), data_(data) {}

  template <typename T>
  bool operator()(T const* const* p, T* residual) const {
    using std::tanh;
    const T* polar = p[0];
    const T* prev = p[2];
    const T* cur = p[3];
    const T* next = p[4];
    const T& h = cur[0];
    const T& v = cur[1];
    const T vs = (next[0] - prev[0]) * T(inv_2dt_);
    const T accel = (next[1] - prev[1]) * T(inv_2dt_);
    const T dT = slots_.delta_t >= 0 ? p[slots_.delta_t][0] : T(0.0);
    const T tau = tau_obs_K_ > 0 ? T(tau_obs_K_) : physics::IsaAtmosphere::Temperature(h, T(dT_K_)) + dT;
    if (!IsPlausibleState(v, tau, h)) return false;
    const T climb = physics::GeometricClimbRate(vs, tau, h);  // as in KinematicDragResidual
    const T sin_gamma = climb / v;
    if (!(sin_gamma < T(0.7) && sin_gamma > T(-0.7))) return false;
    const T fuel = slots_.fuel_factor >= 0 ? p[slots_.fuel_factor][0] : T(data_.fixed_fuel_factor);
    const T m = p[1][0] - fuel * T(data_.burned_icao_kg);
    const StepAir<T> air = EvaluateAir(ctx_, v, climb, tau, h);
    T thrust = slots_.thrust_factor >= 0 ? air.thrust_N * p[slots_.thrust_factor][0] : air.thrust_N;
    if (slots_.thrust_level >= 0) thrust *= p[slots_.thrust_level][0];
    const T cd_energy =
        physics::EnergyDragCoefficient(thrust, m, accel + T(data_.wind_accel_mps2), climb, v, air.qs_N);
    const T cl = T(data_.load_factor) * physics::LiftCoefficientFromCos(m, physics::CosFromSin(sin_gamma), air.qs_N);
    T cd0 = polar[0];
    if (slots_.flap_dcd0 >= 0)  // flaps below the retraction altitude, a 100 ft wide step
      cd0 += p[slots_.flap_dcd0][0] * T(0.5) * (T(1.0) - tanh((h - T(data_.flap_alt_m)) / T(30.48)));
    if (slots_.critical_mach >= 0) {  // Lock's wave drag above the critical Mach
      const T x = v / physics::SpeedOfSoundFromTemperature(tau) - p[slots_.critical_mach][0];
      if (x > T(0.0)) cd0 += T(20.0) * x * x * x * x;
    }
    const T k = physics::InducedDragFactor(polar[1], ctx_.aspect_ratio);
    residual[0] = (cd_energy - physics::PolarDragCoefficient(cd0, k, cl)) * T(inv_sigma_);
    return true;
  }

  // blocks: the five base blocks, then one block of size 1 per present slot
  // (at most 15 parameters: one pass of width-16 Jets).
  static ceres::CostFunction* Create(const AeroContext& ctx, double sigma_cd, double dt_s, double tau_obs_K,
                                     double dT_K, const EffectSlots& slots, const EffectStepData& data) {
    auto* c = new ceres::DynamicAutoDiffCostFunction<KinematicEffectDragResidual, 16>(
        new KinematicEffectDragResidual(ctx, sigma_cd, dt_s, tau_obs_K, dT_K, slots, data));
    for (int s : {2, 1, 2, 2, 2}) c->AddParameterBlock(s);
    for (int i = 0; i < slots.count(); ++i) c->AddParameterBlock(1);
    c->SetNumResiduals(1);
    return c;
  }

 private:
  AeroContext ctx_;
  double inv_sigma_, inv_2dt_, tau_obs_K_, dT_K_;
  EffectSlots slots_;
  EffectStepData data_;
};

// Groundspeed observation with an along-track wind: r = (V + w0 + w1 h / 3048 m - gs_obs) / sigma.
// Blocks: {h, V} at t, {w0, w1}.
class WindSpeedObservation {
 public:
  WindSpeedObservation(double gs_obs_mps, double sigma_mps) : gs_obs_(gs_obs_mps), inv_sigma_(1.0 / sigma_mps) {}
  template <typename T>
  bool operator()(const T* const state, const T* const wind, T* residual) const {
    residual[0] = (state[1] + wind[0] + wind[1] * state[0] / T(3048.0) - T(gs_obs_)) * T(inv_sigma_);
    return true;
  }
  static ceres::CostFunction* Create(double gs_obs_mps, double sigma_mps) {
    return new ceres::AutoDiffCostFunction<WindSpeedObservation, 1, 2, 2>(
        new WindSpeedObservation(gs_obs_mps, sigma_mps));
  }

 private:
  double gs_obs_, inv_sigma_;
};

}  // namespace ste::model
