#include "ste/model/model_options.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ste/model/effect.h"

namespace ste::model {

const char* ToString(ModelKind k) { return k == ModelKind::kPaper ? "paper" : "kinematic"; }

bool FromString(const std::string& s, ModelKind* k) {
  if (s == "paper") { *k = ModelKind::kPaper; return true; }
  if (s == "kinematic") { *k = ModelKind::kKinematic; return true; }
  return false;
}

const char* ToString(MassModel m) {
  switch (m) {
    case MassModel::kPerStep: return "per-step";
    case MassModel::kPerFlight: return "per-flight";
    case MassModel::kTied: return "tied";
  }
  return "?";
}

bool FromString(const std::string& s, MassModel* m) {
  if (s == "per-step") { *m = MassModel::kPerStep; return true; }
  if (s == "per-flight") { *m = MassModel::kPerFlight; return true; }
  if (s == "tied") { *m = MassModel::kTied; return true; }
  return false;
}

ThrustLevel ModelOptions::EffectiveThrustLevel() const {
  ThrustLevel f = thrust_level;
  if (kind != ModelKind::kKinematic) f.log_sd = 0.0;  // the paper's model holds f at its mean
  else
    for (EffectId e : effects.active) e->AdjustThrustLevel(&f);
  return f;
}

double ModelOptions::EPriorSd() const {
  if (e_prior_flat()) return (e_max - e_min) / std::sqrt(12.0);
  // Truncated Normal on [a, b] in standard units: var = s^2 (1 + (a phi(a) - b phi(b)) / Z
  // - ((phi(a) - phi(b)) / Z)^2), Z = Phi(b) - Phi(a).
  const double a = (e_min - e_prior_mean) / e_prior_sd, b = (e_max - e_prior_mean) / e_prior_sd;
  auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); };
  auto Phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  const double Z = Phi(b) - Phi(a), m = (phi(a) - phi(b)) / Z;
  return e_prior_sd * std::sqrt(1.0 + (a * phi(a) - b * phi(b)) / Z - m * m);
}

std::string ModelOptions::EPriorText() const {
  std::ostringstream s;
  if (e_prior_flat())
    s << "uniform on [" << e_min << ", " << e_max << "]";
  else
    s << "Normal(" << e_prior_mean << ", " << e_prior_sd << ") truncated to [" << e_min << ", " << e_max << "]";
  return s.str();
}

bool ModelOptions::Validate(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(cd0_prior_sd)) return fail("cd0 prior sd must be positive");
  if (!std::isfinite(cd0_prior_mean)) return fail("cd0 prior mean must be finite");
  if (!(e_min > 0 && e_min < e_max && e_max <= 1.5)) return fail("need 0 < e_min < e_max <= 1.5");
  if (!(e_prior_sd >= 0) || !std::isfinite(e_prior_sd)) return fail("the sd of e's prior must be >= 0 (0 = flat)");
  if (e_prior_sd > 0 && !(e_prior_mean >= e_min && e_prior_mean <= e_max))
    return fail("the mean of e's prior must lie within [e_min, e_max]");
  if (!positive(sigma_cd)) return fail("sigma_cd must be positive");
  for (double s : {sigma_v_mps, sigma_a_mps2, sigma_vs_mps, sigma_tau_K, sigma_h_m, sigma_gamma_deg})
    if (!positive(s)) return fail("paper-model observation sigmas must be positive");
  for (double s : {obs_sigma_h_m, obs_sigma_v_mps, obs_sigma_vs_mps, accel_walk_sd_mps2, vaccel_walk_sd_mps2})
    if (!positive(s)) return fail("kinematic-model noise levels must be positive");
  if (mass_model == MassModel::kTied && !positive(mass_within_sd_kg))
    return fail("the tied mass model needs a positive within-flight mass sd");
  if (kind == ModelKind::kKinematic && mass_model == MassModel::kPerStep)
    return fail("the kinematic model takes per-flight or tied masses, not per-step masses");
  if (!(recorded_mass_rel_sd > 0 && recorded_mass_rel_sd <= 0.5))
    return fail("the recorded mass's relative sd must be in (0, 0.5]");
  if (!(std::fabs(dT_K) <= 40)) return fail("ISA deviation must be within +-40 K");
  const ThrustLevel& f = thrust_level;
  if (!(positive(f.mean) && f.lower > 0 && f.lower < f.upper && std::isfinite(f.upper) && f.mean >= f.lower &&
        f.mean <= f.upper))
    return fail("the thrust level's mean must lie within its bounds, 0 < lower < upper");
  if (!(std::isfinite(f.log_sd) && f.log_sd >= 0 && f.log_sd <= 1))
    return fail("the thrust level's prior sd of log f must be in [0, 1] (0: held at its mean)");
  const IdleThrustLevel& idle = idle_thrust;
  if (!(positive(idle.mean) && idle.lower > 0 && idle.lower < idle.upper && std::isfinite(idle.upper) &&
        idle.mean >= idle.lower && idle.mean <= idle.upper))
    return fail("the idle thrust level's mean must lie within its bounds, 0 < lower < upper");
  if (!(std::isfinite(idle.log_sd) && idle.log_sd >= 0 && idle.log_sd <= 2))
    return fail("the idle thrust level's prior sd of log f must be in [0, 2] (0: held at its mean)");
  if (!(segment_burn.rel_sd > 0 && segment_burn.rel_sd <= 1 && positive(segment_burn.min_sd_kg)))
    return fail("the segment burn's relative sd must be in (0, 1] and its minimum sd positive");
  if (!(recorded_burn.rel_sd > 0 && recorded_burn.rel_sd <= 1 && positive(recorded_burn.min_sd_kg)))
    return fail("the recorded burn's relative sd must be in (0, 1] and its minimum sd positive");
  if (effects.any() && (kind != ModelKind::kKinematic || mass_model == MassModel::kTied))
    return fail("effect terms extend the kinematic model with per-flight masses only");
  return true;
}

}  // namespace ste::model
