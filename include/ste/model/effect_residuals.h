// Residuals of the kinematic model extended by candidate unmodelled effects
// (ModelOptions::effects): the Delta C_D term with optional effect parameters,
// and the groundspeed observation with an along-track wind. Same physics
// functions as residuals.h; with no effect switched on the drag residual equals
// KinematicDragResidual (tested).
#pragma once

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include <cmath>
#include <utility>
#include <vector>

#include "ste/model/effect.h"
#include "ste/model/residuals.h"

namespace ste::model {

// Where an effect's blocks sit in a drag term's block list. Blocks 0-4 are
// {cd0, e}, {mass}, {h, V} at t-1, t, t+1, as in KinematicDragResidual; the
// effects' blocks follow.
struct EffectHook {
  const Effect* effect = nullptr;
  std::vector<int> slots;  // the effect's blocks at this step, in the order of Effect::blocks()
  int first_constant = 0;  // its Effect::FlightConstants in EffectStepHooks::constants
};

// The effects of one drag term: their hooks in registry order, the constants
// they read, and where a sampled thrust level sits (-1: held fixed).
struct EffectStepHooks {
  std::vector<EffectHook> hooks;
  std::vector<double> constants;
  int thrust_level = -1;
  int count() const {
    int n = thrust_level >= 0;
    for (const EffectHook& h : hooks) n += static_cast<int>(h.slots.size());
    return n;
  }
};

// At most this many blocks per effect at a step.
inline constexpr int kMaxEffectBlocks = 4;

// The kinematic step (EvaluateKinematicStep) with the effects' hooks: each
// active effect modifies the step (Effect::ModifyStep) and shifts its C_D0
// (Effect::ShiftCd0), in registry order. With no effect it equals
// KinematicDragResidual (tested).
class KinematicEffectDragResidual {
 public:
  KinematicEffectDragResidual(const AeroContext& ctx, double sigma_cd, double dt_s, EffectStepHooks hooks,
                              const KinematicStepData& data)
      : ctx_(ctx), inv_sigma_(1.0 / sigma_cd), inv_2dt_(0.5 / dt_s), hooks_(std::move(hooks)), data_(data) {}

  template <typename T>
  bool operator()(T const* const* p, T* residual) const {
    const T vs = (p[4][0] - p[2][0]) * T(inv_2dt_);
    const T accel = (p[4][1] - p[2][1]) * T(inv_2dt_);
    return Residual(p, vs, accel, residual);
  }

  // The step at the state p[3] = {h, V} with the rates vs and accel (the
  // central differences in the fit; SteModel::Steps passes one-sided ones at a
  // flight's ends). The blocks p[2] and p[4] are not read.
  template <typename T>
  bool Step(T const* const* p, const T& vs, const T& accel, KinematicStep<T>* out) const {
    StepModifiers<T> mod;
    if (hooks_.thrust_level >= 0) mod.thrust_level = p[hooks_.thrust_level][0];
    const T* mine[kMaxEffectBlocks];
    auto gather = [&](const EffectHook& h) {
      for (size_t i = 0; i < h.slots.size(); ++i) mine[i] = p[h.slots[i]];
      return static_cast<EffectParameters<T>>(mine);
    };
    for (const EffectHook& h : hooks_.hooks) h.effect->ModifyStep(gather(h), &mod);
    auto cd0_of_step = [&](const T& cd0, const T& h_m, const T& v, const T& tau) {
      T c = cd0;
      for (const EffectHook& h : hooks_.hooks)
        if (h.effect->shifts_cd0())
          h.effect->ShiftCd0(gather(h), hooks_.constants.data() + h.first_constant, h_m, v, tau, &c);
      return c;
    };
    return EvaluateKinematicStep(ctx_, data_, p[0][0], p[0][1], p[1][0], p[3][0], p[3][1], vs, accel, mod, out,
                                 cd0_of_step);
  }

  // The residual at the state p[3] with the rates vs and accel (Step).
  template <typename T>
  bool Residual(T const* const* p, const T& vs, const T& accel, T* residual) const {
    KinematicStep<T> s;
    if (!Step(p, vs, accel, &s)) return false;
    residual[0] = s.aero.delta_cd() * T(inv_sigma_);
    return true;
  }
  // How many effect slots the step reads (blocks after the five base blocks).
  int num_effect_slots() const { return hooks_.count(); }

  // blocks: the five base blocks, then one block of size 1 per effect slot
  // (Jets of width 16: one pass up to 15 parameters, more passes beyond).
  static ceres::CostFunction* Create(const AeroContext& ctx, double sigma_cd, double dt_s, EffectStepHooks hooks,
                                     const KinematicStepData& data, const std::vector<int>& effect_block_sizes) {
    auto* c = new ceres::DynamicAutoDiffCostFunction<KinematicEffectDragResidual, 16>(
        new KinematicEffectDragResidual(ctx, sigma_cd, dt_s, std::move(hooks), data));
    for (int s : {2, 1, 2, 2, 2}) c->AddParameterBlock(s);
    for (int s : effect_block_sizes) c->AddParameterBlock(s);
    c->SetNumResiduals(1);
    return c;
  }

 private:
  AeroContext ctx_;
  double inv_sigma_, inv_2dt_;
  EffectStepHooks hooks_;
  KinematicStepData data_;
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
