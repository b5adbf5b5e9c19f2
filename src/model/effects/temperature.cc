// Temperature: an ISA deviation dT per flight (density, Mach, thrust), for
// flights without a temperature column.
#include "ste/model/effect.h"

namespace ste::model::effects {
namespace {

constexpr EffectPrior kDeltaTPrior{"dT", 0.0, 10.0, -40.0, 40.0};  // [K]

class Temperature final : public EffectWithStep<Temperature> {
 public:
  const char* name() const override { return "temperature"; }
  const char* summary() const override {
    return "per flight, flights without a temperature column: an ISA deviation dT (density, Mach, thrust)";
  }
  std::vector<EffectBlock> blocks() const override { return {{kDeltaTPrior, true, 1}}; }
  std::vector<ReportedParameter> reported() const override {
    // ISA deviations of the lower troposphere stay within about 35 K (polar winter, desert summer).
    return {{"dT_K", ReportedParameter::kNormal, kDeltaTPrior.mean, kDeltaTPrior.sd, -35.0, 35.0,
             "temperature deviations from ISA observed below 10,000 ft"}};
  }
  const ConfoundedFamily* family() const override { return &kThrustAndMassFamily; }
  bool AppliesTo(const trajectory::FlightSeries& f) const override { return f.temperature_obs_K.empty(); }
  std::string WhyNotApplicable() const override {
    return "every flight has a temperature column: no ISA deviation to fit";
  }
  std::string NotIdentifiable() const override {
    return "a per-flight ISA deviation fitted without a temperature column trades against the flight's mass and "
           "C_D0: its value is not identified";
  }

  template <typename T>
  void Modify(EffectParameters<T> p, StepModifiers<T>* m) const {
    m->delta_t_K = p[0][0];
  }
};

}  // namespace

const Effect& TemperatureEffect() {
  static const Temperature e;
  return e;
}

}  // namespace ste::model::effects
