// Wind: an along-track wind w(h) = w0 + w1 h / 3048 m per flight, seen in the
// groundspeed (groundspeed = V + w(h)). Only for flights without airspeed: with
// airspeed the wind is measured (groundspeed - airspeed), not fitted.
#include <cmath>

#include "ste/model/effect.h"
#include "ste/model/effect_residuals.h"

namespace ste::model::effects {
namespace {

constexpr EffectPrior kWindPrior{"wind", 0.0, 15.0, -kNoBound, kNoBound};  // w0 and w1 [m/s]

class Wind final : public EffectWithStep<Wind> {
 public:
  const char* name() const override { return "wind"; }
  const char* summary() const override {
    return "per flight, flights without airspeed: an along-track wind w(h) = w0 + w1 h / 10,000 ft in the groundspeed";
  }
  std::vector<EffectBlock> blocks() const override { return {{kWindPrior, true, 2, false}}; }
  std::vector<ReportedParameter> reported() const override {
    // The wind at 10,000 ft is w0 + w1: its prior sd is sqrt(2) that of each.
    // Surface winds above 30 m/s (58 kt) stop departures; 50 m/s (97 kt) at 10,000 ft is a jet-stream day.
    return {{"wind_sea_level_mps", ReportedParameter::kNormal, kWindPrior.mean, kWindPrior.sd, -30.0, 30.0,
             "the strongest surface winds airliners depart in"},
            {"wind_10000ft_mps", ReportedParameter::kNormal, 2 * kWindPrior.mean, std::sqrt(2.0) * kWindPrior.sd, -50.0,
             50.0, "the strongest winds at 10,000 ft"}};
  }
  std::vector<double> ReportedValues(const double* w, int) const override {
    return {w[0], w[0] + w[1]};  // w(h) = w0 + w1 h / 3048 m, and 3048 m is 10,000 ft
  }
  bool AppliesTo(const trajectory::FlightSeries& f) const override {
    return !trajectory::IsAirRelative(f.airspeed_source);
  }
  std::string WhyNotApplicable() const override {
    return "every flight has airspeed: the wind is measured (groundspeed - airspeed), not fitted";
  }
  std::string NotIdentifiable() const override {
    return "a per-flight wind fitted without airspeed trades against the flight's mass and C_D0: its value is not "
           "identified";
  }
  std::string NoMarkReason() const override {
    return " (without airspeed a wind trades off against the flight's mass and C_D0)";
  }
  bool observes_speed() const override { return true; }
  ceres::CostFunction* SpeedObservation(double speed_obs_mps, double sigma_mps) const override {
    return WindSpeedObservation::Create(speed_obs_mps, sigma_mps);
  }
};

}  // namespace

const Effect& WindEffect() {
  static const Wind e;
  return e;
}

}  // namespace ste::model::effects
