// Bank: the load factor of turns, n = sqrt(1 + (V dpsi/dt / g)^2), inferred
// from the track rate where no roll was recorded. No parameter.
#include <algorithm>
#include <cmath>

#include "ste/model/effect.h"
#include "ste/physics/constants.h"

namespace ste::model::effects {
namespace {

// Below this track rate a climb is straight: no turn leaves a mark.
constexpr double kTurnRate_degps = 0.5;

class Bank final : public EffectWithStep<Bank> {
 public:
  const char* name() const override { return "bank"; }
  const char* summary() const override { return "the load factor of turns, from the track rate (no parameter)"; }
  bool AppliesTo(const trajectory::FlightSeries& f) const override { return f.load_factor.empty(); }
  std::string WhyNotApplicable() const override {
    return "every flight has a roll column: its load factor is in the base model";
  }
  std::string NoMarkPossible(const std::vector<trajectory::FlightSeries>& flights) const override {
    for (const trajectory::FlightSeries& f : flights)  // the steps with a Delta C_D term
      for (size_t t = 1; t + 1 < f.size() && t < f.track_rate_radps.size(); ++t)
        if (std::fabs(f.track_rate_radps[t]) > kTurnRate_degps * M_PI / 180.0) return "";
    return "no turns in the data (track rate below 0.5 deg/s): no mark possible";
  }
  void PrepareStep(const StepInput& in, KinematicStepData* d) const override {
    const trajectory::FlightSeries& f = in.flight;
    if (in.t >= f.track_rate_radps.size() || !std::isfinite(f.track_rate_radps[in.t])) return;
    const double turn = f.tas_mps[in.t] * f.track_rate_radps[in.t] / physics::kG0_mps2;  // tan(bank)
    d->load_factor = std::sqrt(1.0 + turn * turn);
  }
};

}  // namespace

const Effect& BankEffect() {
  static const Bank e;
  return e;
}

}  // namespace ste::model::effects
