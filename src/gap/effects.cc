#include "ste/gap/effects.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "internal/text.h"

namespace ste::gap {

const std::vector<Effect>& AllEffects() { return model::AllEffectIds(); }

const char* ToString(Effect e) { return e->name(); }

const ConfoundedFamily* FamilyOf(Effect e) { return e->family(); }

std::string EffectVocabulary() {
  std::string out;
  for (Effect e : AllEffects()) out += std::string(out.empty() ? "" : "\n") + e->name() + ": " + e->summary();
  return out;
}

bool FromString(const std::string& name, Effect* e) { return model::FindEffect(name, e); }

std::string ToString(const EffectSet& s, const char* separator) {
  if (s.empty()) return "none";
  std::string out;
  for (Effect e : s) out += (out.empty() ? "" : separator) + std::string(ToString(e));
  return out;
}

EffectSet ParseEffects(const std::string& list) {
  EffectSet out;
  for (const std::string& raw : internal::Split(list, ',')) {
    const std::string name = internal::Lower(internal::Trim(raw));
    if (name.empty()) continue;
    Effect e;
    if (!FromString(name, &e)) {
      std::string known;
      for (Effect x : AllEffects()) known += std::string(known.empty() ? "" : ", ") + ToString(x);
      throw std::invalid_argument("unknown effect '" + name + "' (known: " + known + ")");
    }
    if (!Contains(out, e)) out.push_back(e);
  }
  return out;
}

bool Contains(const EffectSet& s, Effect e) { return std::find(s.begin(), s.end(), e) != s.end(); }

bool HasDataShift(const EffectSet& s) {
  return std::any_of(s.begin(), s.end(), [](Effect e) { return e->is_data_shift(); });
}

bool HasAlternativeForm(const EffectSet& s) {
  return std::any_of(s.begin(), s.end(), [](Effect e) { return e->has_alternative_form(); });
}

model::ModelOptions WithEffects(const model::ModelOptions& base, const EffectSet& s) {
  model::ModelOptions o = base;
  o.effects.active.clear();
  for (Effect e : s) o.effects.Add(e);
  return o;
}

const std::vector<LagStream>& AllLagStreams() {
  static const std::vector<LagStream> all = {LagStream::kVelocityMessage, LagStream::kGroundspeed};
  return all;
}

const char* ToString(LagStream s) {
  switch (s) {
    case LagStream::kVelocityMessage: return "velocity message";
    case LagStream::kGroundspeed: return "groundspeed";
  }
  return "?";
}

trajectory::FlightSeries ShiftStream(const trajectory::FlightSeries& f, StreamShift s) {
  const int shift = s.steps;
  const int n = static_cast<int>(f.size());
  const int m = n - std::abs(shift);
  if (m < 5) throw std::invalid_argument("ShiftStream: too few steps left after the shift");
  const int lo = std::max(0, -shift);  // first kept index of the other streams
  trajectory::FlightSeries g = f;
  auto take = [&](const std::vector<double>& v, int offset) {
    if (v.empty()) return v;
    return std::vector<double>(v.begin() + lo + offset, v.begin() + lo + offset + m);
  };
  // The speed and what is derived from it move in either form; roll (BDS 5,0)
  // goes with the track rate.
  for (auto* v : {&g.tas_mps, &g.accel_mps2, &g.tas_obs_mps, &g.groundspeed_obs_mps, &g.track_rate_radps,
                  &g.wind_accel_mps2, &g.load_factor})
    *v = take(*v, shift);
  g.vs_obs_mps = take(g.vs_obs_mps, s.stream == LagStream::kVelocityMessage ? shift : 0);
  for (auto* v : {&g.altitude_m, &g.vs_mps, &g.gamma_rad, &g.altitude_obs_m, &g.temperature_obs_K, &g.mass_obs_kg})
    *v = take(*v, 0);
  g.time_s.resize(m);
  for (int t = 0; t < m; ++t) g.time_s[t] = t * f.dt_s;
  g.t0_epoch_s = f.t0_epoch_s + lo * f.dt_s;
  // gamma follows from the shifted speed
  for (int t = 0; t < m; ++t) g.gamma_rad[t] = std::asin(std::clamp(g.vs_mps[t] / g.tas_mps[t], -1.0, 1.0));
  return g;
}

double PriorDistance(const std::string& parameter, double value, const model::ModelOptions& base) {
  for (Effect e : AllEffects())
    for (const model::ReportedParameter& p : e->reported()) {
      if (parameter != p.name) continue;
      switch (p.prior) {
        case model::ReportedParameter::kNormal: return (value - p.mean) / p.sd;
        case model::ReportedParameter::kLogAboutBaseLevel: return std::log(value / base.thrust_level.mean) / p.sd;
        case model::ReportedParameter::kNoPrior: return NAN;
      }
    }
  throw std::invalid_argument("PriorDistance: no effect has a parameter named '" + parameter + "'");
}

}  // namespace ste::gap
