// Where the config effect's flaps retract when the retraction follows each
// flight's acceleration: at the start of the first sustained acceleration
// below 6,000 ft, not at a brief speed wobble, and at the fallback altitude
// for a flight that accelerates only higher up or not at all.
#include <gtest/gtest.h>

#include "ste/model/ste_model.h"

namespace ste::model {
namespace {

// A climb at 5 m/s from 900 m, 1 s steps, accelerating at `accel` from step
// `start` on (and at 0.5 m/s^2 for `wobble_steps` steps at step 30).
trajectory::FlightSeries Climb(int n, int start, double accel, int wobble_steps = 0) {
  trajectory::FlightSeries f;
  f.dt_s = 1.0;
  for (int t = 0; t < n; ++t) {
    f.time_s.push_back(t);
    f.altitude_m.push_back(900.0 + 5.0 * t);
    f.accel_mps2.push_back(t >= start ? accel : (t >= 30 && t < 30 + wobble_steps ? 0.5 : 0.0));
    f.tas_mps.push_back(130.0);
  }
  return f;
}

TEST(FlapRetractionAltitude, IsWhereTheFirstSustainedAccelerationStarts) {
  EXPECT_DOUBLE_EQ(FlapRetractionAltitude(Climb(400, 120, 0.4), 1219.2), 900.0 + 5.0 * 120);
  // A 5-step wobble at 0.5 m/s^2 averages 0.125 over 20 s: not an acceleration.
  EXPECT_DOUBLE_EQ(FlapRetractionAltitude(Climb(400, 120, 0.4, 5), 1219.2), 900.0 + 5.0 * 120);
}

TEST(FlapRetractionAltitude, FallsBackWithoutAnAccelerationBelow6000Ft) {
  EXPECT_DOUBLE_EQ(FlapRetractionAltitude(Climb(400, 1000, 0.4), 1219.2), 1219.2);  // never accelerates
  // Accelerating from step 300 (2,400 m, 7,900 ft): above the clean-up altitude.
  EXPECT_DOUBLE_EQ(FlapRetractionAltitude(Climb(400, 300, 0.4), 1219.2), 1219.2);
  EXPECT_DOUBLE_EQ(FlapRetractionAltitude(Climb(10, 0, 0.4), 1219.2), 1219.2);     // shorter than 20 s
}

}  // namespace
}  // namespace ste::model
