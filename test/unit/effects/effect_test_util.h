// One effect's drag residual at a fixed A320 step, for the effects' own tests:
// the step's Delta C_D with the effect's blocks set, and its Jacobian check.
#pragma once

#include <vector>

#include "../model/gradient_check_util.h"
#include "ste/model/effect_registry.h"
#include "ste/model/effect_residuals.h"

namespace ste::model::test_support {

// {cd0, e}, {mass}, {h, V} at t-1, t, t+1 (1 s apart): VS 10 m/s, a 0.25 m/s^2.
inline const std::vector<std::vector<double>> kStepBlocks = {
    {0.024, 0.9}, {65000}, {2990, 150.0}, {3000, 150.2}, {3010, 150.5}};

// The residual of the step with effect `e` alone, its in-step blocks set to
// `values` (in the order of Effect::blocks()), its flight constants `constants`.
inline ceres::CostFunction* EffectStepCost(EffectId e, const std::vector<std::vector<double>>& values,
                                           const KinematicStepData& d, std::vector<double> constants = {},
                                           double sigma_cd = 0.005) {
  EffectStepHooks hooks;
  EffectHook h;
  h.effect = &*e;
  std::vector<int> sizes;
  for (size_t i = 0; i < values.size(); ++i) {
    h.slots.push_back(5 + static_cast<int>(i));
    sizes.push_back(static_cast<int>(values[i].size()));
  }
  hooks.hooks.push_back(h);
  hooks.constants = std::move(constants);
  return KinematicEffectDragResidual::Create(A320Context(), sigma_cd, 1.0, hooks, d, sizes);
}

inline double EffectDeltaCd(EffectId e, const std::vector<std::vector<double>>& values, const KinematicStepData& d,
                            std::vector<double> constants = {}) {
  std::vector<std::vector<double>> blocks = kStepBlocks;
  for (const auto& v : values) blocks.push_back(v);
  const double sigma = 0.005;
  return EvaluateCost(EffectStepCost(e, values, d, std::move(constants), sigma), blocks) * sigma;
}

inline void ExpectEffectGradientOk(EffectId e, const std::vector<std::vector<double>>& values,
                                   const KinematicStepData& d, std::vector<double> constants = {}) {
  std::vector<std::vector<double>> blocks = kStepBlocks;
  for (const auto& v : values) blocks.push_back(v);
  ExpectGradientOk(EffectStepCost(e, values, d, std::move(constants)), blocks);
}

// The step's quantities without effects (EvaluateStep), for hand-derived shifts.
struct PlainStep {
  double h = 3000, v = 150.2, vs = 10.0, a = 0.25, m = 65000, cd0 = 0.024, e = 0.9;
  double tau = physics::IsaAtmosphere::Temperature(3000.0, 0.0);
  StepAero<double> Aero(double mass, double vs_mps, double tau_K) const {
    return EvaluateStep(A320Context(), cd0, e, mass, v, a, vs_mps, tau_K, h, std::asin(vs_mps / v));
  }
  StepAero<double> Aero() const { return Aero(m, vs, tau); }
};

}  // namespace ste::model::test_support
