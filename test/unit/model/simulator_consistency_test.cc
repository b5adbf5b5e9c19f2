// The kinematic drag residual on the simulator's truth: in a climb through warm air with a
// banked turn, the model's energy balance (pressure-altitude rate turned into the geometric
// climb rate, the roll's load factor in the lift) must vanish at every step, as the
// simulator integrates it independently (sim::SimulateClimb: dh/dt from the power balance
// with dz/dh = T / T_std, C_L = n m g cos(gamma) / (q S)).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/residuals.h"
#include "ste/sim/simulator.h"

namespace ste::model {
namespace {

TEST(SimulatorConsistency, KinematicResidualVanishesOnTheTruthOfAWarmBankedClimb) {
  const aircraft::AircraftSpec ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  sim::SimOptions o;
  o.typecode = "A320";
  o.cd0 = 0.022;
  o.oswald_e = 0.8;
  o.mass_kg = 66000;
  o.dT_K = 20.0;
  o.effects.bank_rad = 25.0 * M_PI / 180.0;
  o.effects.bank_duration_s = 120.0;
  o.seed = 4;
  const sim::SimulatedFlight f = sim::SimulateClimb(ac, o);
  const sim::TruthSeries& tr = f.truth;
  AeroContext ctx;
  ctx.wing_area_m2 = ac.wing_area_m2;
  ctx.aspect_ratio = ac.aspect_ratio;
  ctx.thrust = ac.MakeThrust(physics::ThrustForm::kExact);  // the simulator's
  const double e = 1.0 / (M_PI * ac.aspect_ratio * f.k);
  double worst = 0.0, worst_ratio = 1.0, max_n = 1.0;
  double worst_pressure_rate = 0.0, worst_wings_level = 0.0;  // the two terms left out, one at a time
  for (size_t i = 0; i < tr.size(); ++i) {
    // One residual per truth step: its own temperature, wind rate and load factor.
    const KinematicDragResidual r(ctx, 1.0, 1.0, 0.0, tr.temperature_K[i], o.dT_K, tr.wind_accel_mps2[i],
                                  tr.load_factor[i]);
    double dcd = 0.0;
    ASSERT_TRUE(r.Residual(tr.cd0[i], e, tr.mass_kg[i], tr.altitude_m[i], tr.tas_mps[i], tr.hdot_mps[i],
                           tr.accel_mps2[i], f.effects.thrust_factor_effective, &dcd));
    worst = std::max(worst, std::fabs(dcd));
    // The pressure-altitude rate taken as the climb rate: the geometric factor undone.
    const double undo = physics::IsaAtmosphere::StandardTemperature(tr.altitude_m[i]) / tr.temperature_K[i];
    double dcd_p = 0.0, dcd_level = 0.0;
    ASSERT_TRUE(r.Residual(tr.cd0[i], e, tr.mass_kg[i], tr.altitude_m[i], tr.tas_mps[i], tr.hdot_mps[i] * undo,
                           tr.accel_mps2[i], f.effects.thrust_factor_effective, &dcd_p));
    const KinematicDragResidual level(ctx, 1.0, 1.0, 0.0, tr.temperature_K[i], o.dT_K, tr.wind_accel_mps2[i], 1.0);
    ASSERT_TRUE(level.Residual(tr.cd0[i], e, tr.mass_kg[i], tr.altitude_m[i], tr.tas_mps[i], tr.hdot_mps[i],
                               tr.accel_mps2[i], f.effects.thrust_factor_effective, &dcd_level));
    worst_pressure_rate = std::max(worst_pressure_rate, std::fabs(dcd_p));
    worst_wings_level = std::max(worst_wings_level, std::fabs(dcd_level));
    worst_ratio = std::max(worst_ratio, tr.vs_mps[i] / tr.hdot_mps[i]);
    max_n = std::max(max_n, tr.load_factor[i]);
  }
  EXPECT_LT(worst, 1e-9);  // Delta C_D
  // Each term matters here: without it the residual is far from 0.
  EXPECT_GT(worst_pressure_rate, 1e-3) << "climb-rate factor";
  EXPECT_GT(worst_wings_level, 1e-3) << "load factor";
  EXPECT_GT(worst_ratio, 1.07);  // the case is warm enough to tell
  EXPECT_NEAR(max_n, 1.0 / std::cos(25.0 * M_PI / 180.0), 1e-9);  // and banked
}

}  // namespace
}  // namespace ste::model
