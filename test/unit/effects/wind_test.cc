// The wind effect: an along-track wind profile in the groundspeed.
#include <gtest/gtest.h>

#include "effect_test_util.h"
#include "ste/trajectory/flight.h"

namespace ste::model {
namespace {
using namespace test_support;

TEST(WindEffect, GroundspeedIsAirspeedPlusTheProfile) {
  // w(h) = w0 + w1 h / 3048 m: at 3048 m the wind is w0 + w1.
  const Effect& e = *effects::Wind();
  ASSERT_TRUE(e.observes_speed());
  const double r = EvaluateCost(e.SpeedObservation(170.0, 1.0), {{3048.0, 150.0}, {5.0, 12.0}});
  EXPECT_NEAR(r, 150.0 + 5.0 + 12.0 - 170.0, 1e-12);
  ExpectGradientOk(e.SpeedObservation(170.0, 1.0), {{3000.0, 150.0}, {5.0, 12.0}});
  const double w[2] = {5.0, 12.0};
  EXPECT_EQ(e.ReportedValues(w, 2), (std::vector<double>{5.0, 17.0}));
}

TEST(WindEffect, LeavesTheStepAloneAndAppliesOnlyWithoutAirspeed) {
  const double base = PlainStep().Aero().delta_cd();
  EXPECT_NEAR(EffectDeltaCd(effects::Wind(), {}, {}), base, 1e-15);  // its block is not in the step
  trajectory::FlightSeries f;
  f.airspeed_source = trajectory::AirspeedSource::kGroundspeed;
  EXPECT_TRUE(effects::Wind()->AppliesTo(f));
  EXPECT_EQ(effects::Wind()->added_flight_parameters(f), 2);
  f.airspeed_source = trajectory::AirspeedSource::kTas;
  EXPECT_FALSE(effects::Wind()->AppliesTo(f));
}

}  // namespace
}  // namespace ste::model
