// Thrust: the thrust level of the maximum-climb model (ModelOptions::
// thrust_level), sampled with a wide two-sided prior about the base model's,
// log f ~ N(log f_base, kThrustCandidateLogSd), whatever the base model holds.
// It adds no block of its own: it widens the base model's level, so the
// model's thrust_level block carries it.
#include <algorithm>

#include "ste/model/effect.h"

namespace ste::model::effects {
namespace {

class ThrustLevelCandidate final : public EffectWithStep<ThrustLevelCandidate> {
 public:
  const char* name() const override { return "thrust"; }
  const char* summary() const override {
    return "shared: the thrust level, sampled with a wide prior about the base model's";
  }
  std::vector<ReportedParameter> reported() const override {
    // Real climbs need 1.1-1.5 times the maximum-climb model (recorder flights);
    // below 0.75 the engine could not fly the climb it is fitted to.
    return {{"thrust_level", ReportedParameter::kLogAboutBaseLevel, 0.0, kThrustCandidateLogSd, 0.75, 1.6,
             "the maximum-climb level measured on recorder flights, 1.1-1.5, with margin"}};
  }
  const ConfoundedFamily* family() const override { return &kThrustAndMassFamily; }
  std::string NoMarkReason() const override { return " (it trades off against C_D0 and mass)"; }
  bool extends_the_model() const override { return false; }
  int added_shared_parameters() const override { return 1; }
  void AdjustThrustLevel(ThrustLevel* f) const override { f->log_sd = std::max(f->log_sd, kThrustCandidateLogSd); }
};

}  // namespace

const Effect& ThrustLevelEffect() {
  static const ThrustLevelCandidate e;
  return e;
}

}  // namespace ste::model::effects
