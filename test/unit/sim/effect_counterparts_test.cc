// The simulator's effect counterparts: keyed by the estimator's effect names,
// each one switched on by its setter and by its blind-study draw.
#include "ste/sim/effect_counterparts.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "ste/model/effect_registry.h"

namespace ste::sim {
namespace {

TEST(EffectCounterparts, AreKeyedByTheNamesOfTheModelsEffects) {
  std::set<std::string> names;
  for (const EffectCounterpart& c : EffectCounterparts()) {
    model::EffectId id;
    EXPECT_TRUE(model::FindEffect(c.name, &id)) << c.name << " is not a candidate effect of the model";
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
  }
  EXPECT_EQ(EffectNames().size(), EffectCounterparts().size());
  EXPECT_EQ(FindEffectCounterpart("compressibility"), nullptr);  // no wave drag in the simulator's climbs
}

TEST(EffectCounterparts, EachSetterAndEachDrawSwitchesItsEffectOnAlone) {
  for (const EffectCounterpart& c : EffectCounterparts()) {
    Effects e;
    ASSERT_FALSE(c.active(e)) << c.name;
    c.set(c.name == std::string("thrust") ? 1.15 : 0.1, &e);  // a level of 1 is no effect
    EXPECT_EQ(e.ActiveNames(), std::vector<std::string>{c.name});
    std::string why;
    EXPECT_TRUE(e.Validate(&why)) << c.name << ": " << why;
    Effects drawn;
    std::mt19937_64 rng(7);
    const std::string what = DrawEffectMagnitude(c.name, rng, &drawn);
    EXPECT_NE(what, "none");
    EXPECT_EQ(drawn.ActiveNames(), std::vector<std::string>{c.name}) << what;
    EXPECT_TRUE(drawn.Validate(&why)) << c.name << " drawn as " << what << ": " << why;
  }
  Effects none;
  std::mt19937_64 rng(7);
  EXPECT_EQ(DrawEffectMagnitude("none", rng, &none), "none");
  EXPECT_FALSE(none.any());
}

TEST(EffectCounterparts, OptionsAreParsedByTheirOwnRules) {
  Effects e;
  std::string why;
  ASSERT_TRUE(ParseEffect("lag=2,stream=altitude", &e, &why)) << why;
  EXPECT_EQ(e.lag_stream, LagStream::kAltitude);
  ASSERT_TRUE(ParseEffect("config=0.02,alt_ft=5000,k=1.2", &e, &why)) << why;
  EXPECT_DOUBLE_EQ(e.config_retract_alt_m, 5000 * 0.3048);
  EXPECT_FALSE(ParseEffect("lag=2,stream=sideways", &e, &why));
  EXPECT_NE(why.find("stream 'sideways' unknown"), std::string::npos) << why;
  EXPECT_FALSE(ParseEffect("bank=20,duration=long", &e, &why));
  EXPECT_NE(why.find("option duration value 'long' is not a finite number"), std::string::npos) << why;
  EXPECT_FALSE(ParseEffect("derate=0.1,k=2", &e, &why));
  EXPECT_NE(why.find("(allowed: none)"), std::string::npos) << why;
}

}  // namespace
}  // namespace ste::sim
