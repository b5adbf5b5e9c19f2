#include "ste/gap/effects.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ste/internal/text.h"
#include "ste/model/effect_priors.h"

namespace ste::gap {

namespace {

// A lower thrust (derate, thrust level), a warmer day (less thrust, thinner
// air) and a burning mass all change the excess power smoothly over a climb,
// as a heavier aircraft or a higher C_D0 does: only data on the mass, the
// fuel or the air, or a segment where thrust matters less, separate them.
const ConfoundedFamily kThrustAndMass = {
    "thrust and mass",
    "a known mass (a mass column), fuel flow, airspeed with a temperature column, or the idle descent of the same "
    "flights"};

using P = EffectParameter;
constexpr double kWindSd = model::kWindPrior.sd;

}  // namespace

const std::vector<EffectInfo>& EffectTable() {
  // clang-format off
  static const std::vector<EffectInfo> table = {
      {Effect::kWind, "wind",
       "per flight, flights without airspeed: an along-track wind w(h) = w0 + w1 h / 10,000 ft in the groundspeed",
       {{"wind_sea_level_mps", P::kNormal, model::kWindPrior.mean, kWindSd},
        {"wind_10000ft_mps", P::kNormal, 2 * model::kWindPrior.mean, std::sqrt(2.0) * kWindSd}},  // w0 + w1
       nullptr},
      {Effect::kTemperature, "temperature",
       "per flight, flights without a temperature column: an ISA deviation dT (density, Mach, thrust)",
       {{"dT_K", P::kNormal, model::kDeltaTPrior.mean, model::kDeltaTPrior.sd}}, &kThrustAndMass},
      {Effect::kDerate, "derate", "shared: a factor on the maximum-climb thrust, at most 1.3",
       {{"thrust_factor", P::kNormal, model::kThrustFactorPrior.mean, model::kThrustFactorPrior.sd}}, &kThrustAndMass},
      {Effect::kThrust, "thrust", "shared: the thrust level, sampled with a wide prior about the base model's",
       {{"thrust_level", P::kLogAboutBaseLevel, 0.0, model::kThrustCandidateLogSd}}, &kThrustAndMass},
      {Effect::kBank, "bank", "the load factor of turns, from the track rate (no parameter)", {}, nullptr},
      {Effect::kConfig, "config", "shared: a flap Delta C_D0 below the flaps' retraction altitude",
       {{"flap_dcd0", P::kNormal, model::kFlapDcd0Prior.mean, model::kFlapDcd0Prior.sd}}, nullptr},
      {Effect::kFuelBurn, "fuelburn", "shared: a factor on the ICAO fuel flow the mass loses",
       {{"fuel_factor", P::kNormal, model::kFuelFactorPrior.mean, model::kFuelFactorPrior.sd}}, &kThrustAndMass},
      {Effect::kLag, "lag", "a time shift of the velocity message or the groundspeed against the altitude",
       {{"lag_s", P::kNoPrior, 0.0, 0.0}}, nullptr},
      {Effect::kCompressibility, "compressibility", "shared: the critical Mach of a wave drag 20 (M - M_cr)^4",
       {{"critical_mach", P::kNormal, model::kCriticalMachPrior.mean, model::kCriticalMachPrior.sd}}, nullptr},
  };
  // clang-format on
  return table;
}

const EffectInfo& Info(Effect e) {
  for (const EffectInfo& i : EffectTable())
    if (i.effect == e) return i;
  throw std::logic_error("gap::Info: an effect without an entry in EffectTable");
}

const std::vector<Effect>& AllEffects() {
  static const std::vector<Effect> all = [] {
    std::vector<Effect> v;
    for (const EffectInfo& i : EffectTable()) v.push_back(i.effect);
    return v;
  }();
  return all;
}

const char* ToString(Effect e) { return Info(e).name; }

const ConfoundedFamily* FamilyOf(Effect e) { return Info(e).family; }

std::string EffectVocabulary() {
  std::string out;
  for (const EffectInfo& i : EffectTable()) out += std::string(out.empty() ? "" : "\n") + i.name + ": " + i.summary;
  return out;
}

bool FromString(const std::string& name, Effect* e) {
  for (Effect x : AllEffects())
    if (name == ToString(x)) {
      *e = x;
      return true;
    }
  return false;
}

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

model::ModelOptions WithEffects(const model::ModelOptions& base, const EffectSet& s) {
  model::ModelOptions o = base;
  o.effects.wind = Contains(s, Effect::kWind);
  o.effects.temperature = Contains(s, Effect::kTemperature);
  o.effects.derate = Contains(s, Effect::kDerate);
  o.effects.thrust = Contains(s, Effect::kThrust);
  o.effects.bank = Contains(s, Effect::kBank);
  o.effects.config = Contains(s, Effect::kConfig);
  o.effects.fuelburn = Contains(s, Effect::kFuelBurn);
  o.effects.compressibility = Contains(s, Effect::kCompressibility);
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
  for (const EffectInfo& i : EffectTable())
    for (const EffectParameter& p : i.parameters) {
      if (parameter != p.name) continue;
      switch (p.prior) {
        case EffectParameter::kNormal: return (value - p.mean) / p.sd;
        case EffectParameter::kLogAboutBaseLevel: return std::log(value / base.thrust_level.mean) / p.sd;
        case EffectParameter::kNoPrior: return NAN;
      }
    }
  throw std::invalid_argument("PriorDistance: no effect has a parameter named '" + parameter + "'");
}

}  // namespace ste::gap
