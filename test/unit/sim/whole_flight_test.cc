// Whole flights of the simulator: after the climb, the cruise holds T = D
// level, the descent's truth satisfies the energy balance with idle thrust
// (checked here by finite differences of the truth's own altitude and speed,
// independently of the simulator's rates), the speeds follow the Mach and CAS
// holds, the fuel is burned, and the observed file cuts into the climb,
// high climb, cruise and descent that the estimator's --phases reads.
#include "ste/sim/whole_flight.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ste/physics/atmosphere.h"
#include "ste/physics/constants.h"
#include "ste/physics/drag_polar.h"
#include "ste/trajectory/phases.h"
#include "ste/units.h"

namespace ste::sim {
namespace {
using physics::IsaAtmosphere;
using units::kFoot_m;
using units::kKnot_mps;

aircraft::AircraftSpec A320() { return aircraft::AircraftDatabase::Builtin().Find("A320"); }

SimOptions Climb() {
  SimOptions o;
  o.typecode = "A320";
  o.cd0 = 0.022;
  o.oswald_e = 0.75;
  o.mass_kg = 62000;
  o.seed = 21;
  return o;
}

TEST(WholeFlight, CruiseAndIdleDescentHoldTheirEnergyBalance) {
  WholeFlightOptions wf;
  wf.idle_thrust_level = 1.3;
  WholeFlightRecord rec;
  const auto ac = A320();
  const SimulatedFlight f = SimulateWholeFlight(ac, Climb(), wf, &rec);
  const TruthSeries& t = f.truth;
  const double dt = f.options.integration_dt_s, k = 1.0 / (M_PI * ac.aspect_ratio * 0.75);
  const physics::TurbofanThrust thrust = ac.MakeThrust(physics::ThrustForm::kExact);
  EXPECT_NEAR(rec.cruise_alt_m / kFoot_m, 28000, 50);
  EXPECT_NEAR(rec.top_of_descent_s - rec.top_of_climb_s, wf.cruise_s, dt);
  EXPECT_LT(t.altitude_m.back() / kFoot_m, 9000);
  EXPECT_GT(t.altitude_m.back() / kFoot_m, 8900);
  EXPECT_LT(rec.mass_top_of_descent_kg, rec.mass_top_of_climb_kg);  // the cruise burns fuel
  EXPECT_LT(rec.mass_end_kg, rec.mass_top_of_descent_kg);
  double worst = 0;
  size_t descent_steps = 0;
  // 0 climb, 1 cruise, 2 descent at the cruise Mach, 3 descent at the CAS: the
  // finite differences are taken where a step and its neighbours are in one.
  auto phase = [&](size_t i) {
    if (t.time_s[i] <= rec.top_of_climb_s + 1e-6) return 0;
    if (t.time_s[i] <= rec.top_of_descent_s + 1e-6) return 1;
    return std::fabs(t.mach[i] - rec.cruise_mach) < 1e-9 ? 2 : 3;
  };
  for (size_t i = 1; i + 1 < t.size(); ++i) {
    if (phase(i) == 0 || phase(i - 1) != phase(i) || phase(i + 1) != phase(i)) continue;
    const double h = t.altitude_m[i], v = t.tas_mps[i], m = t.mass_kg[i];
    const double qs = physics::DynamicPressureArea(IsaAtmosphere::Density(h, 0.0), v, ac.wing_area_m2);
    const double a = (t.tas_mps[i + 1] - t.tas_mps[i - 1]) / (2 * dt);
    const double vs = (t.height_m[i + 1] - t.height_m[i - 1]) / (2 * dt);
    const double cl = m * physics::kG0_mps2 * std::sqrt(1 - (vs / v) * (vs / v)) / qs;
    const double drag = qs * (0.022 + k * cl * cl);
    const bool descending = phase(i) >= 2;
    // The cruise: level, T = D. The descent: T = 1.3 x 7 % of the take-off formula.
    const double thr = descending ? 1.3 * 0.07 * thrust.Takeoff(v, h, 0.0) : drag;
    if (!descending) {
      EXPECT_NEAR(t.thrust_N[i], drag, 1e-6 * drag);
      EXPECT_EQ(t.vs_mps[i], 0.0);
    }
    const double r = (thr - drag) * v - m * v * a - m * physics::kG0_mps2 * vs;
    worst = std::max(worst, std::fabs(r) / (drag * v));
    if (descending) {
      ++descent_steps;
      EXPECT_LT(t.vs_mps[i], -3.0) << i;  // 600 ft/min and more down at idle
      // Mach held above the crossover, CAS below it.
      if (t.cas_mps[i] < rec.descent_cas_mps - 0.5) {
        EXPECT_NEAR(t.mach[i], rec.cruise_mach, 1e-6);
      }
      if (t.mach[i] < rec.cruise_mach - 1e-3) {
        EXPECT_NEAR(t.cas_mps[i], rec.descent_cas_mps, 1e-6);
      }
    }
  }
  EXPECT_GT(descent_steps, 3000u);
  // Finite differences of a 0.1 s grid: second-order error on the order of 1e-5 of T V.
  EXPECT_LT(worst, 1e-4);
  EXPECT_NEAR(rec.descent_cas_mps / kKnot_mps, 290, 1.0);
}

TEST(WholeFlight, ObservedFileCutsIntoTheFlightsPhases) {
  const SimulatedFlight f = SimulateWholeFlight(A320(), Climb(), WholeFlightOptions());
  const std::vector<trajectory::PhaseSegment> phases = trajectory::SegmentPhases(f.observed);
  std::vector<trajectory::FlightPhase> seen;
  for (const auto& p : phases)
    if (seen.empty() || seen.back() != p.phase) seen.push_back(p.phase);
  using P = trajectory::FlightPhase;
  EXPECT_EQ(seen, (std::vector<P>{P::kInitialClimb, P::kClimb, P::kClimbHigh, P::kCruise, P::kDescent,
                                  P::kDescentLow}));
  for (const auto& p : phases) {
    if (p.phase == P::kCruise) {
      EXPECT_NEAR(p.duration_s(), 1200, 90);
    }
  }
}

TEST(WholeFlight, EffectsWithoutACounterpartAfterTheClimbAreRefused) {
  SimOptions o = Climb();
  std::string why;
  ASSERT_TRUE(ParseEffect("wind=20", &o.effects, &why)) << why;
  EXPECT_THROW(SimulateWholeFlight(A320(), o, WholeFlightOptions()), std::invalid_argument);
  WholeFlightOptions bad;
  bad.end_alt_ft = 27000;  // within 2,000 ft of cruise
  EXPECT_FALSE(bad.Validate(&why));
  EXPECT_THROW(SimulateWholeFlight(A320(), Climb(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace ste::sim

namespace ste::sim {
namespace {

// With a level-off rate of 300 ft/min a flight too heavy for its cruise altitude levels off where its
// climb, holding its speed, falls below it (its rate there, from the truth's own altitudes), cruises
// there and descends; a light one climbs on to the cruise altitude.
TEST(WholeFlight, AFlightTooHeavyForItsCruiseAltitudeLevelsOffAtItsCeiling) {
  SimOptions heavy = Climb();
  heavy.cd0 = 0.026;
  heavy.mass_kg = 74000;
  WholeFlightOptions wf;
  wf.cruise_alt_ft = 35000;
  wf.level_off_rate_fpm = 300;
  WholeFlightRecord rec;
  const SimulatedFlight f = SimulateWholeFlight(A320(), heavy, wf, &rec);
  const double ceiling_ft = rec.cruise_alt_m / kFoot_m;
  EXPECT_LT(ceiling_ft, 33000.0);
  EXPECT_GT(ceiling_ft, kLevelOffFloor_ft);
  EXPECT_NEAR(f.options.end_alt_ft, ceiling_ft, 1.0);
  // The pressure-altitude rate over the last 30 s of the climb: about the ceiling's 300 ft/min.
  const TruthSeries& t = f.truth;
  size_t toc = 0;
  while (t.time_s[toc] < rec.top_of_climb_s - 1e-6) ++toc;
  const size_t back = static_cast<size_t>(std::lround(30.0 / f.options.integration_dt_s));
  const double rate_fpm = (t.altitude_m[toc] - t.altitude_m[toc - back]) / kFoot_m / 0.5;
  EXPECT_GT(rate_fpm, 250.0);
  EXPECT_LT(rate_fpm, 450.0);
  EXPECT_GT(rec.end_s, rec.top_of_descent_s);  // cruise and descent follow
  std::string why;
  WholeFlightOptions bad = wf;
  bad.level_off_rate_fpm = -1;
  EXPECT_FALSE(bad.Validate(&why));
  // A light aircraft is not stopped short.
  SimOptions light = Climb();
  light.mass_kg = 52000;
  WholeFlightRecord rec_light;
  WholeFlightOptions to_fl280;
  to_fl280.level_off_rate_fpm = 300;
  SimulateWholeFlight(A320(), light, to_fl280, &rec_light);
  EXPECT_NEAR(rec_light.cruise_alt_m / kFoot_m, to_fl280.cruise_alt_ft, 200.0);
  // Without the rule the heavy one must reach 35,000 ft and cannot: the error says what to do.
  try {
    WholeFlightOptions must_reach = wf;
    must_reach.level_off_rate_fpm = 0;
    SimulateWholeFlight(A320(), heavy, must_reach);
    ADD_FAILURE() << "the heavy flight reached 35,000 ft";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--level-off-rate"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ste::sim
