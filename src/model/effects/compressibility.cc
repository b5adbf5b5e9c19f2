// Compressibility: Lock's wave drag 20 (M - M_cr)^4 above a critical Mach
// M_cr shared by the flights.
#include "ste/model/effect.h"
#include "ste/physics/atmosphere.h"

namespace ste::model::effects {
namespace {

constexpr EffectPrior kCriticalMachPrior{"critical_mach", 0.75, 0.05, 0.3, 1.0};

class Compressibility final : public EffectWithStep<Compressibility> {
 public:
  const char* name() const override { return "compressibility"; }
  const char* summary() const override { return "shared: the critical Mach of a wave drag 20 (M - M_cr)^4"; }
  std::vector<EffectBlock> blocks() const override { return {{kCriticalMachPrior, false, 1}}; }
  std::vector<ReportedParameter> reported() const override {
    // Transonic drag rise of airliner wings starts between Mach 0.6 and 0.9.
    return {{"critical_mach", ReportedParameter::kNormal, kCriticalMachPrior.mean, kCriticalMachPrior.sd, 0.6, 0.9,
             "the drag-divergence Mach of airliner wings"}};
  }
  bool shifts_cd0() const override { return true; }

  template <typename T>
  void Cd0(EffectParameters<T> p, const double*, const T&, const T& v, const T& tau, T* cd0) const {
    const T x = v / physics::SpeedOfSoundFromTemperature(tau) - p[0][0];
    if (x > T(0.0)) *cd0 += T(20.0) * x * x * x * x;
  }
};

}  // namespace

const Effect& CompressibilityEffect() {
  static const Compressibility e;
  return e;
}

}  // namespace ste::model::effects
