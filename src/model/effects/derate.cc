// Derate: a factor on the maximum-climb thrust shared by the flights, at most
// 1.3 (a reduced-thrust climb lowers it; the `thrust` effect is the two-sided level).
#include "ste/model/effect.h"

namespace ste::model::effects {
namespace {

constexpr EffectPrior kThrustFactorPrior{"thrust_factor", 1.0, 0.1, 0.5, 1.3};

class Derate final : public EffectWithStep<Derate> {
 public:
  const char* name() const override { return "derate"; }
  const char* summary() const override { return "shared: a factor on the maximum-climb thrust, at most 1.3"; }
  std::vector<EffectBlock> blocks() const override { return {{kThrustFactorPrior, false, 1}}; }
  std::vector<ReportedParameter> reported() const override {
    // Operators derate by up to about 25 % (climb 1 and 2); 40 % is beyond any.
    return {{"thrust_factor", ReportedParameter::kNormal, kThrustFactorPrior.mean, kThrustFactorPrior.sd, 0.6, 1.05,
             "a climb derate of at most 40 %"}};
  }
  const ConfoundedFamily* family() const override { return &kThrustAndMassFamily; }
  std::string NoMarkReason() const override { return " (it trades off against C_D0 and mass)"; }

  template <typename T>
  void Modify(EffectParameters<T> p, StepModifiers<T>* m) const {
    m->thrust_factor = p[0][0];
  }
};

}  // namespace

const Effect& DerateEffect() {
  static const Derate e;
  return e;
}

}  // namespace ste::model::effects
