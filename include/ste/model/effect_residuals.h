// Residuals of the kinematic model extended by candidate unmodelled effects
// (ModelOptions::effects): the Delta C_D term with optional effect parameters,
// and the groundspeed observation with an along-track wind. Same physics
// functions as residuals.h; with no effect switched on the drag residual equals
// KinematicDragResidual (tested).
#pragma once

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include <cmath>

#include "ste/model/effect_priors.h"
#include "ste/model/residuals.h"

namespace ste::model {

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

// A step's data with the effects': where the flaps of the config effect retract.
struct EffectStepData {
  KinematicStepData step;  // burned_kg is the ICAO-flow burn when the fuel effect scales it;
                           // load_factor may come from the bank effect's track rate
  double flap_alt_m = 1219.2;
};

// The kinematic step (EvaluateKinematicStep) with the effect parameters of
// `slots`: a thrust factor and level, a flap C_D0 below the retraction
// altitude, a factor on the fuel burned, a critical Mach of the wave drag, a
// per-flight ISA deviation. With no slot it equals KinematicDragResidual (tested).
class KinematicEffectDragResidual {
 public:
  KinematicEffectDragResidual(const AeroContext& ctx, double sigma_cd, double dt_s, const EffectSlots& slots,
                              const EffectStepData& data)
      : ctx_(ctx), inv_sigma_(1.0 / sigma_cd), inv_2dt_(0.5 / dt_s), slots_(slots), data_(data) {}

  template <typename T>
  bool operator()(T const* const* p, T* residual) const {
    const T vs = (p[4][0] - p[2][0]) * T(inv_2dt_);
    const T accel = (p[4][1] - p[2][1]) * T(inv_2dt_);
    KinematicStep<T> s;
    if (!Step(p, vs, accel, &s)) return false;
    residual[0] = s.aero.delta_cd() * T(inv_sigma_);
    return true;
  }

  // The step at the state p[3] = {h, V} with the rates vs and accel (the
  // central differences in the fit; SteModel::Steps passes one-sided ones at a
  // flight's ends). The blocks p[2] and p[4] are not read.
  template <typename T>
  bool Step(T const* const* p, const T& vs, const T& accel, KinematicStep<T>* out) const {
    using std::tanh;
    StepModifiers<T> mod;
    if (slots_.thrust_factor >= 0) mod.thrust_factor = p[slots_.thrust_factor][0];
    if (slots_.thrust_level >= 0) mod.thrust_level = p[slots_.thrust_level][0];
    if (slots_.delta_t >= 0) mod.delta_t_K = p[slots_.delta_t][0];
    if (slots_.fuel_factor >= 0) mod.fuel_factor = p[slots_.fuel_factor][0];
    auto cd0_of_step = [&](const T& cd0, const T& h, const T& v, const T& tau) {
      T c = cd0;
      if (slots_.flap_dcd0 >= 0)  // flaps below the retraction altitude, a 100 ft wide step
        c += p[slots_.flap_dcd0][0] * T(0.5) * (T(1.0) - tanh((h - T(data_.flap_alt_m)) / T(30.48)));
      if (slots_.critical_mach >= 0) {  // Lock's wave drag above the critical Mach
        const T x = v / physics::SpeedOfSoundFromTemperature(tau) - p[slots_.critical_mach][0];
        if (x > T(0.0)) c += T(20.0) * x * x * x * x;
      }
      return c;
    };
    return EvaluateKinematicStep(ctx_, data_.step, p[0][0], p[0][1], p[1][0], p[3][0], p[3][1], vs, accel, mod, out,
                                 cd0_of_step);
  }

  // blocks: the five base blocks, then one block of size 1 per present slot
  // (at most 15 parameters: one pass of width-16 Jets).
  static ceres::CostFunction* Create(const AeroContext& ctx, double sigma_cd, double dt_s, const EffectSlots& slots,
                                     const EffectStepData& data) {
    auto* c = new ceres::DynamicAutoDiffCostFunction<KinematicEffectDragResidual, 16>(
        new KinematicEffectDragResidual(ctx, sigma_cd, dt_s, slots, data));
    for (int s : {2, 1, 2, 2, 2}) c->AddParameterBlock(s);
    for (int i = 0; i < slots.count(); ++i) c->AddParameterBlock(1);
    c->SetNumResiduals(1);
    return c;
  }

 private:
  AeroContext ctx_;
  double inv_sigma_, inv_2dt_;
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
