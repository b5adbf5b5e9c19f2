// Fuel burn: a factor c on the ICAO fuel flow the mass loses, shared by the
// flights: m_t = m_f - c burned_icao(t).
#include "ste/model/effect.h"

namespace ste::model::effects {
namespace {

constexpr EffectPrior kFuelFactorPrior{"fuel_factor", 1.0, 1.0, 0.0, 5.0};

class FuelBurn final : public EffectWithStep<FuelBurn> {
 public:
  const char* name() const override { return "fuelburn"; }
  const char* summary() const override { return "shared: a factor on the ICAO fuel flow the mass loses"; }
  std::vector<EffectBlock> blocks() const override { return {{kFuelFactorPrior, false, 1}}; }
  std::vector<ReportedParameter> reported() const override {
    // The fuel model is a factor on the engine's fuel flow: a fifth to three times it.
    return {{"fuel_factor", ReportedParameter::kNormal, kFuelFactorPrior.mean, kFuelFactorPrior.sd, 0.2, 3.0,
             "a fifth to three times the engine's fuel model"}};
  }
  const ConfoundedFamily* family() const override { return &kThrustAndMassFamily; }
  std::string NoMarkReason() const override { return " (it trades off against C_D0 and mass)"; }
  // The burn it scales is the ICAO flow's, whether or not the base model burns fuel.
  void PrepareStep(const StepInput& in, KinematicStepData* d) const override { d->burned_kg = in.burned_icao_kg; }

  template <typename T>
  void Modify(EffectParameters<T> p, StepModifiers<T>* m) const {
    m->fuel_factor = p[0][0];
  }
};

}  // namespace

const Effect& FuelBurnEffect() {
  static const FuelBurn e;
  return e;
}

}  // namespace ste::model::effects
