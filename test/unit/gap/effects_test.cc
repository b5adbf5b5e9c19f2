// Effect vocabulary parsing and the stream shifts of the lag candidate.
#include "ste/gap/effects.h"
#include "ste/gap/set_fit.h"
#include "ste/model/ste_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

namespace ste::gap {
namespace {

TEST(Effects, ParsesNamesAndRejectsUnknownOnes) {
  const EffectSet s = ParseEffects(" wind, Bank,wind,lag ");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(ToString(s), "wind+bank+lag");
  EXPECT_EQ(ToString(EffectSet{}), "none");
  try {
    ParseEffects("wind,flaps");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'flaps'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("compressibility"), std::string::npos);
  }
}

TEST(Effects, SwitchesModelTermsAndLeavesLagToTheData) {
  const model::ModelOptions o = WithEffects({}, {model::effects::Derate(), model::effects::Lag()});
  EXPECT_TRUE(o.effects.Has(model::effects::Derate()));
  EXPECT_TRUE(o.effects.Has(model::effects::Lag()));  // carried, but it adds nothing to the model
  for (Effect e : {model::effects::Wind(), model::effects::Bank(), model::effects::Config(), model::effects::FuelBurn()})
    EXPECT_FALSE(o.effects.Has(e)) << ToString(e);
  EXPECT_TRUE(o.effects.any());
  EXPECT_FALSE(WithEffects({}, {model::effects::Lag()}).effects.any());
  EXPECT_FALSE(WithEffects({}, {model::effects::Thrust()}).effects.any());  // it widens the base's level only
}

trajectory::FlightSeries Ramp(int n) {
  trajectory::FlightSeries f;
  f.dt_s = 1.0;
  for (int t = 0; t < n; ++t) {
    f.time_s.push_back(t);
    f.altitude_m.push_back(1000.0 + 10.0 * t);
    f.altitude_obs_m.push_back(1000.0 + 10.0 * t);
    f.vs_mps.push_back(10.0);
    f.vs_obs_mps.push_back(100.0 + t);  // marks the index in the velocity stream
    f.tas_mps.push_back(150.0 + t);
    f.tas_obs_mps.push_back(150.0 + t);
    f.accel_mps2.push_back(1.0);
    f.gamma_rad.push_back(0.05);
  }
  return f;
}

TEST(Effects, ShiftReadsTheVelocityStreamLater) {
  const trajectory::FlightSeries f = Ramp(20);
  const trajectory::FlightSeries g = ShiftStream(f, {3, LagStream::kVelocityMessage});  // velocity lags by 3 s: read it 3 s later
  ASSERT_EQ(g.size(), 17u);
  EXPECT_DOUBLE_EQ(g.altitude_m[0], f.altitude_m[0]);
  EXPECT_DOUBLE_EQ(g.tas_obs_mps[0], f.tas_obs_mps[3]);
  EXPECT_DOUBLE_EQ(g.vs_obs_mps[16], f.vs_obs_mps[19]);
  const trajectory::FlightSeries h = ShiftStream(f, {-2, LagStream::kVelocityMessage});
  ASSERT_EQ(h.size(), 18u);
  EXPECT_DOUBLE_EQ(h.altitude_m[0], f.altitude_m[2]);
  EXPECT_DOUBLE_EQ(h.tas_obs_mps[0], f.tas_obs_mps[0]);
  EXPECT_DOUBLE_EQ(h.t0_epoch_s, f.t0_epoch_s + 2.0);
  EXPECT_THROW(ShiftStream(Ramp(6), {2, LagStream::kGroundspeed}), std::invalid_argument);
}

TEST(Effects, AGroundspeedShiftLeavesTheVerticalRateWithTheAltitude) {
  const trajectory::FlightSeries f = Ramp(20);
  const trajectory::FlightSeries g = ShiftStream(f, {3, LagStream::kGroundspeed});
  ASSERT_EQ(g.size(), 17u);
  EXPECT_DOUBLE_EQ(g.tas_obs_mps[0], f.tas_obs_mps[3]);
  EXPECT_DOUBLE_EQ(g.vs_obs_mps[0], f.vs_obs_mps[0]);  // reported vertical rate: altitude's time
  EXPECT_DOUBLE_EQ(g.altitude_obs_m[16], f.altitude_obs_m[16]);
  const trajectory::FlightSeries h = ShiftStream(f, {-2, LagStream::kGroundspeed});
  EXPECT_DOUBLE_EQ(h.vs_obs_mps[0], f.vs_obs_mps[2]);
  EXPECT_DOUBLE_EQ(h.tas_obs_mps[0], f.tas_obs_mps[0]);
}

// Each parameter is judged against its own prior; a lag has none (a 30 s
// shift of 10 s data is not "3 prior sd" of anything), and a name no effect has
// is an error rather than the wind's prior.
TEST(Effects, PriorDistanceUsesEachParametersOwnPrior) {
  model::ModelOptions base;
  base.thrust_level.mean = 1.15;
  EXPECT_DOUBLE_EQ(PriorDistance("dT_K", 20.0, base), 2.0);                      // N(0, 10)
  EXPECT_DOUBLE_EQ(PriorDistance("thrust_factor", 0.8, base), -2.0);             // N(1, 0.1)
  EXPECT_DOUBLE_EQ(PriorDistance("critical_mach", 0.65, base), -2.0);            // N(0.75, 0.05)
  EXPECT_NEAR(PriorDistance("thrust_level", 1.15 * std::exp(0.3), base), 2.0, 1e-12);  // log f ~ N(log 1.15, 0.15)
  EXPECT_DOUBLE_EQ(PriorDistance("wind_sea_level_mps", -30.0, base), -2.0);      // w0 ~ N(0, 15)
  EXPECT_NEAR(PriorDistance("wind_10000ft_mps", 30.0, base), 2.0 / std::sqrt(2.0), 1e-12);  // w0 + w1
  EXPECT_TRUE(std::isnan(PriorDistance("lag_s", 30.0, base)));
  EXPECT_THROW(PriorDistance("wind_mps", 1.0, base), std::invalid_argument);
}

// One entry per effect, in registry order, with unique names; the parameters
// the fits report (set_fit.h's shared blocks, the per-flight ones) are each
// reported by exactly one effect, so none is judged against another's prior.
TEST(Effects, TheRegistryCoversEveryEffectAndEveryReportedParameter) {
  const std::vector<Effect>& all = AllEffects();
  ASSERT_EQ(all.size(), model::Registry().size());
  std::set<std::string> names, parameters;
  for (size_t k = 0; k < all.size(); ++k) {
    EXPECT_EQ(all[k].index, static_cast<int>(k));
    EXPECT_TRUE(names.insert(all[k]->name()).second) << all[k]->name();
    EXPECT_FALSE(std::string(all[k]->summary()).empty());
    for (const model::ReportedParameter& p : all[k]->reported())
      EXPECT_TRUE(parameters.insert(p.name).second) << p.name;
  }
  const model::ModelOptions every = WithEffects(model::ModelOptions{}, AllEffects());  // thrust: a sampled level
  std::vector<std::string> reported;
  const model::SteModel m =
      model::BuildSteModel(aircraft::AircraftDatabase::Builtin().Find("A320"), {Ramp(20)}, every);
  for (int b : m.SharedEffectBlocks()) reported.push_back(m.program.block(b).name);
  EXPECT_EQ(reported.size(), 5u);
  for (const char* n : {"dT_K", "wind_sea_level_mps", "wind_10000ft_mps", "lag_s"}) reported.push_back(n);
  for (const std::string& n : reported) EXPECT_EQ(parameters.count(n), 1u) << n;
  EXPECT_NE(EffectVocabulary().find("compressibility: "), std::string::npos);
}

}  // namespace
}  // namespace ste::gap
