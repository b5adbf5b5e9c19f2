// Lag: a time shift of the velocity message or the groundspeed against the
// altitude. Not a model term: the diagnosis shifts the data
// (gap::ShiftStream) and searches the shift.
#include "ste/model/effect.h"

namespace ste::model::effects {
namespace {

class Lag final : public EffectWithStep<Lag> {
 public:
  const char* name() const override { return "lag"; }
  const char* summary() const override {
    return "a time shift of the velocity message or the groundspeed against the altitude";
  }
  // Position and velocity messages are each broadcast twice a second; an
  // offset between the streams of a feed or a receiver is seconds (0.3-4 s on
  // the real sets). A stream held back by more than 15 s is a reception gap.
  std::vector<ReportedParameter> reported() const override {
    return {{"lag_s", ReportedParameter::kNoPrior, 0, 0, -15.0, 15.0,
             "an offset between the ADS-B position and velocity streams"}};
  }
  bool is_data_shift() const override { return true; }
  bool extends_the_model() const override { return false; }
  int added_shared_parameters() const override { return 1; }
};

}  // namespace

const Effect& LagEffect() {
  static const Lag e;
  return e;
}

}  // namespace ste::model::effects
