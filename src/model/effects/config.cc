// Config: a flap Delta C_D0 shared by the flights, below the altitude where
// the flaps retract (EffectTerms::config_alt_m, or where each flight's first
// sustained acceleration starts: EffectTerms::config_at_acceleration).
#include <algorithm>
#include <cmath>

#include "ste/model/effect.h"
#include "ste/units.h"

namespace ste::model::effects {
namespace {

constexpr EffectPrior kFlapDcd0Prior{"flap_dcd0", 0.0, 0.05, 0.0, kNoBound};
constexpr double kFlapStepWidth_m = 30.48;  // the retraction as a 100 ft wide step

// Where the flaps retract on a flight when they follow its acceleration: the
// altitude at which its first sustained acceleration (dV/dt above 0.15 m/s^2
// on average over 20 s) starts below 6,000 ft, where airlines clean up the
// wing; `fallback_m` for a flight without one.
double FlapRetractionAltitude(const trajectory::FlightSeries& f, double fallback_m) {
  constexpr double kAccelerating_mps2 = 0.15;  // the phase threshold of docs/gap.md
  constexpr double kSustained_s = 20.0;
  constexpr double kCleanUpBelow_m = 6000.0 * units::kFoot_m;
  const size_t n = f.size();
  const size_t w = std::max<size_t>(1, static_cast<size_t>(std::lround(kSustained_s / std::max(f.dt_s, 1e-3))));
  if (f.accel_mps2.size() < n || n < w) return fallback_m;
  double sum = 0;
  for (size_t t = 0; t < w; ++t) sum += f.accel_mps2[t];
  for (size_t t = 0;; ++t) {  // window [t, t + w)
    if (f.altitude_m[t] >= kCleanUpBelow_m) break;
    if (sum / w > kAccelerating_mps2) {  // the window holds it: where within the window it starts
      for (size_t k = t; k < t + w; ++k)
        if (f.accel_mps2[k] > kAccelerating_mps2) return f.altitude_m[k];
    }
    if (t + w >= n) break;
    sum += f.accel_mps2[t + w] - f.accel_mps2[t];
  }
  return fallback_m;
}

class Config final : public EffectWithStep<Config> {
 public:
  const char* name() const override { return "config"; }
  const char* summary() const override {
    return "shared: a flap Delta C_D0 below the flaps' retraction altitude";
  }
  std::vector<EffectBlock> blocks() const override { return {{kFlapDcd0Prior, false, 1}}; }
  std::vector<ReportedParameter> reported() const override {
    // Full landing flaps add about 0.08 (the paper's increments); more is not a flap setting.
    return {{"flap_dcd0", ReportedParameter::kNormal, kFlapDcd0Prior.mean, kFlapDcd0Prior.sd, 0.0, 0.1,
             "at most the landing-flap increment, 0.08, with margin"}};
  }
  bool has_alternative_form() const override { return true; }
  std::string FormNote(bool at_acceleration) const override {
    return at_acceleration ? "flaps retracting where each flight's first acceleration starts (below 6,000 ft)"
                           : "flaps retracting at 4,000 ft";
  }
  std::vector<double> FlightConstants(const trajectory::FlightSeries& f, const ModelOptions& o) const override {
    const EffectTerms& e = o.effects;
    return {e.config_at_acceleration ? FlapRetractionAltitude(f, e.config_alt_m) : e.config_alt_m};
  }
  bool shifts_cd0() const override { return true; }

  template <typename T>
  void Cd0(EffectParameters<T> p, const double* flap_alt_m, const T& h, const T&, const T&, T* cd0) const {
    using std::tanh;
    *cd0 += p[0][0] * T(0.5) * (T(1.0) - tanh((h - T(flap_alt_m[0])) / T(kFlapStepWidth_m)));
  }
};

}  // namespace

const Effect& ConfigEffect() {
  static const Config e;
  return e;
}

}  // namespace ste::model::effects
