#include "ste/sim/effect_counterparts.h"

#include <cmath>
#include <cstdio>

#include "ste/units.h"

namespace ste::sim {
namespace {

bool Number(const std::string& s, double* v, std::string* why) {
  char* end = nullptr;
  *v = s.empty() ? NAN : std::strtod(s.c_str(), &end);
  if (!s.empty() && end == s.c_str() + s.size() && std::isfinite(*v)) return true;
  if (why) *why = "value '" + s + "' is not a finite number";
  return false;
}

std::string Printf(const char* format, double a, double b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

}  // namespace

bool EffectCounterpartOption::Set(const std::string& value, Effects* e, std::string* why) const {
  if (parse) return parse(value, e, why);
  double y;
  if (!Number(value, &y, why)) return false;
  set_number(y, e);
  return true;
}

const std::vector<EffectCounterpart>& EffectCounterparts() {
  using units::kDeg_rad;
  using units::kFoot_m;
  using units::kKnot_mps;
  static const std::vector<EffectCounterpart> table = {
      {"wind", [](double kt, Effects* e) { e->wind_ref_mps = kt * kKnot_mps; },
       [](const Effects& e) { return e.wind_ref_mps != 0; },
       {EffectCounterpartOption{"ref_ft", [](double y, Effects* e) { e->wind_ref_alt_m = y * kFoot_m; }},
        EffectCounterpartOption{"inertia", [](double y, Effects* e) { e->wind_shear_inertia = y != 0.0; }}},
       [](std::mt19937_64& rng, UniformDraw& u, double sign, Effects* e) {
         const double kt = sign * (15.0 + 20.0 * u(rng));
         e->wind_ref_mps = kt * kKnot_mps;
         return Printf("%.0f kt at 10000 ft", kt);
       }},
      {"temperature", [](double K, Effects* e) { e->temperature_dT_K = K; },
       [](const Effects& e) { return e.temperature_dT_K != 0; }, {},
       [](std::mt19937_64& rng, UniformDraw& u, double sign, Effects* e) {
         e->temperature_dT_K = sign * (8.0 + 12.0 * u(rng));
         return Printf("%+.1f K", e->temperature_dT_K);
       }},
      {"derate", [](double x, Effects* e) { e->derate = x; }, [](const Effects& e) { return e.derate != 0; }, {},
       [](std::mt19937_64& rng, UniformDraw& u, double, Effects* e) {
         e->derate = 0.08 + 0.12 * u(rng);
         return Printf("%.0f %% thrust reduction", 100 * e->derate);
       }},
      {"thrust", [](double f, Effects* e) { e->thrust_level = f; },
       [](const Effects& e) { return e.thrust_level != 1.0; }, {},
       [](std::mt19937_64& rng, UniformDraw& u, double sign, Effects* e) {
         // Two-sided: 10-22 % in log above or below the model's level (0.80-0.90 or 1.11-1.25).
         e->thrust_level = std::exp(sign * (0.10 + 0.12 * u(rng)));
         return Printf("thrust level x %.3f", e->thrust_level);
       }},
      {"bank", [](double deg, Effects* e) { e->bank_rad = deg * kDeg_rad; },
       [](const Effects& e) { return e.bank_rad != 0; },
       {EffectCounterpartOption{"duration", [](double y, Effects* e) { e->bank_duration_s = y; }},
        EffectCounterpartOption{"roll_rate", [](double y, Effects* e) { e->bank_roll_rate_radps = y * kDeg_rad; }}},
       [](std::mt19937_64& rng, UniformDraw& u, double, Effects* e) {
         e->bank_rad = (25.0 + 10.0 * u(rng)) * kDeg_rad;
         e->bank_duration_s = 120.0 + 60.0 * u(rng);
         return Printf("%.0f deg bank, %.0f s", e->bank_rad / kDeg_rad, e->bank_duration_s);
       }},
      {"config", [](double dcd0, Effects* e) { e->config_dcd0 = dcd0; },
       [](const Effects& e) { return e.config_dcd0 != 0 || e.config_k_factor != 1.0; },
       {EffectCounterpartOption{"alt_ft", [](double y, Effects* e) { e->config_retract_alt_m = y * kFoot_m; }},
        EffectCounterpartOption{"k", [](double y, Effects* e) { e->config_k_factor = y; }}},
       [](std::mt19937_64& rng, UniformDraw& u, double, Effects* e) {
         e->config_dcd0 = 0.015 + 0.015 * u(rng);
         return Printf("flap dC_D0 %.3f below 4000 ft", e->config_dcd0);
       }},
      {"fuelburn", [](double x, Effects* e) { e->fuelburn = x; }, [](const Effects& e) { return e.fuelburn != 0; },
       {},
       [](std::mt19937_64& rng, UniformDraw& u, double, Effects* e) {
         e->fuelburn = 1.0 + u(rng);
         return Printf("%.1f x ICAO flow", e->fuelburn);
       }},
      {"lag", [](double s, Effects* e) { e->lag_s = s; }, [](const Effects& e) { return e.lag_s != 0; },
       {{"stream", nullptr,
         [](const std::string& v, Effects* e, std::string* why) {
           if (FromString(v, &e->lag_stream)) return true;
           if (why) *why = "stream '" + v + "' unknown (velocity, vertical_rate, groundspeed, altitude)";
           return false;
         }}},
       [](std::mt19937_64& rng, UniformDraw& u, double, Effects* e) {
         e->lag_s = 2.0 + u(rng);
         return Printf("velocity %.1f s late", e->lag_s);
       }},
  };
  return table;
}

const EffectCounterpart* FindEffectCounterpart(const std::string& name) {
  for (const EffectCounterpart& c : EffectCounterparts())
    if (name == c.name) return &c;
  return nullptr;
}

std::string DrawEffectMagnitude(const std::string& name, std::mt19937_64& rng, Effects* e) {
  UniformDraw u(0.0, 1.0);
  const double sign = u(rng) < 0.5 ? -1.0 : 1.0;
  const EffectCounterpart* c = FindEffectCounterpart(name);
  return c ? c->draw(rng, u, sign, e) : "none";
}

}  // namespace ste::sim
