// Idle descents and whole flights in the model: the idle thrust against the
// take-off formula it is defined by, the idle drag residual against central
// differences, the mass tie between the series of one flight, and an idle
// descent integrated here from a known polar (independently of the model's
// code path: the energy balance solved for the descent rate) whose MAP fit
// recovers C_D0 and e.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gradient_check_util.h"
#include "ste/aircraft/aircraft_db.h"
#include "ste/fit/descent_check.h"
#include "ste/fit/map_fit.h"
#include "ste/model/ste_model.h"
#include "ste/physics/atmosphere.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"
#include "ste/units.h"

namespace ste::model {
namespace {
using test_support::A320Context;
using test_support::EvaluateCost;
using test_support::ExpectGradientOk;

AeroContext IdleContext() {
  AeroContext ctx = A320Context();
  ctx.regime = ThrustRegime::kIdle;
  return ctx;
}

TEST(IdleDescent, IdleThrustIsSevenPercentOfTheTakeoffFormula) {
  const AeroContext ctx = IdleContext();
  for (double h : {3500.0, 6000.0, 9500.0})
    for (double v : {150.0, 200.0, 240.0}) {
      const double tau = physics::IsaAtmosphere::Temperature(h, 0.0);
      const StepAir<double> air = EvaluateAir(ctx, v, -10.0, tau, h);
      const double takeoff = ctx.thrust.Takeoff(v, h, 0.0);
      EXPECT_NEAR(air.thrust_N, 0.07 * takeoff, 1e-9 * takeoff) << h << " " << v;
      // Far below the maximum-climb thrust at the same point.
      EXPECT_LT(air.thrust_N, 0.3 * ctx.thrust.Climb(v, h, 0.0, 0.0));
      EXPECT_GT(air.thrust_N, 0.0);
    }
}

TEST(IdleDescent, IdleResidualGradientMatchesCentralDifferences) {
  const AeroContext ctx = IdleContext();
  for (double f : {0.5, 1.0, 2.0})
    for (double tau_obs : {-1.0, 250.0})
      ExpectGradientOk(KinematicLevelDragResidual::Create(ctx, 0.005, 1.0, 30.0, tau_obs, 0.0),
                       {{0.022, 0.8}, {62000}, {8008, 200.2}, {8000, 200.0}, {7992, 199.9}, {f}});
  ExpectGradientOk(KinematicDragResidual::Create(ctx, 0.005, 1.0, 30.0, -1.0, 0.0),
                   {{0.022, 0.8}, {62000}, {8008, 200.2}, {8000, 200.0}, {7992, 199.9}});
}

// Why a descent alone does not identify its mass: without thrust, D / (q S)
// and C_L both scale with the mass, so the mass s m with C_D0 s and e s gives
// s times the Delta C_D of (C_D0, e, m) at every step: the same relative misfit
// (fit::PhaseSetFit::mass_identified). The idle thrust is what breaks it.
TEST(IdleDescent, WithoutThrustADescentScalesMassWithCd0AndE) {
  const AeroContext ctx = IdleContext();
  const std::vector<std::vector<double>> states = {{8008, 200.2}, {8000, 200.0}, {7992, 199.9}};
  auto residual = [&](double cd0, double e, double m, double level) {
    std::vector<std::vector<double>> blocks = {{cd0, e}, {m}};
    blocks.insert(blocks.end(), states.begin(), states.end());
    blocks.push_back({level});
    return EvaluateCost(KinematicLevelDragResidual::Create(ctx, 0.005, 1.0, 0.0, -1.0, 0.0), blocks);
  };
  const double r = residual(0.022, 0.8, 60000, 0.0);
  ASSERT_GT(std::fabs(r), 0.1);
  for (double s : {0.8, 1.15}) {
    EXPECT_NEAR(residual(0.022 * s, 0.8 * s, 60000 * s, 0.0), s * r, 1e-9 * std::fabs(r)) << s;
    // With the idle thrust the scaling no longer holds.
    EXPECT_GT(std::fabs(residual(0.022 * s, 0.8 * s, 60000 * s, 1.0) - s * residual(0.022, 0.8, 60000, 1.0)), 1e-3);
  }
}

// Two simulated climbs as the series of one flight, the second relabelled a
// descent an hour later: the model's structure, not its physics, is checked.
std::vector<trajectory::FlightSeries> ClimbAndDescent() {
  std::vector<trajectory::FlightSeries> out = test_support::SimulatedA320Climbs(2, 5);
  for (auto& s : out) s.flight_key = "one flight";
  out[1].phase = trajectory::FlightPhase::kDescent;
  out[1].t0_epoch_s = out[0].t0_epoch_s + out[0].time_s.back() + 3600.0;
  return out;
}

TEST(IdleDescent, SeriesOfOneFlightAreTiedByTheFuelBurnedBetween) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ModelOptions o;
  const SteModel m = BuildSteModel(ac, ClimbAndDescent(), o);
  ASSERT_GE(m.idle_level_block, 0);
  EXPECT_EQ(m.LevelBlockOf(1), m.idle_level_block);
  EXPECT_EQ(m.ContextOf(1).regime, ThrustRegime::kIdle);
  EXPECT_EQ(m.ContextOf(0).regime, ThrustRegime::kMaxClimb);
  EXPECT_EQ(m.layout[0].tie_to, -1);
  ASSERT_EQ(m.layout[1].tie_to, 0);
  // B = the climb's own burn + an hour at 16.5 mg/(N s) against m g / (0.866 E_max).
  const double e_max = 0.5 * std::sqrt(M_PI * ac.aspect_ratio * o.e_prior_mean / o.cd0_prior_mean);
  const double gap = 16.5e-6 * ac.mass_prior().mean_kg * 9.80665 / (std::sqrt(3.0) / 2 * e_max) * 3600.0;
  EXPECT_NEAR(m.layout[1].tie_burn_kg, m.layout[0].burned_kg.back() + gap, 1e-6 * gap);
  EXPECT_GT(gap, 1500.0);  // an A320 burns 2-3 t an hour in cruise
  EXPECT_LT(gap, 3500.0);
  EXPECT_NEAR(m.layout[1].tie_burn_sd_kg, 0.4 * m.layout[1].tie_burn_kg, 1e-9);
  // The descent burns at idle: far less than the climb over a similar window.
  const double climb_rate = m.layout[0].burned_kg.back() / m.flights[0].time_s.back();
  const double descent_rate = m.layout[1].burned_kg.back() / m.flights[1].time_s.back();
  EXPECT_LT(descent_rate, 0.3 * climb_rate);
  // Without a key the series are flights of their own.
  auto apart = ClimbAndDescent();
  for (auto& s : apart) s.flight_key.clear();
  const SteModel a = BuildSteModel(ac, apart, o);
  EXPECT_EQ(a.layout[1].tie_to, -1);
}

// With a recorded fuel used on both series, B is its difference between the
// series' starts (sd 2 %), and each series' mass loss is the recorded one: the
// engine model and the gap's cruise guess are not used.
TEST(IdleDescent, ARecordedFuelFlowTiesTheMassesInsteadOfTheModel) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ModelOptions o;
  std::vector<trajectory::FlightSeries> flights = ClimbAndDescent();
  const double rate_kg_s = 1.5;  // two engines in a climb
  const double start_of[2] = {100.0, 100.0 + 4200.0 * rate_kg_s / 1.5};
  for (int k = 0; k < 2; ++k) {
    trajectory::FlightSeries& s = flights[k];
    s.fuel_used_obs_kg.resize(s.size());
    for (size_t t = 0; t < s.size(); ++t) s.fuel_used_obs_kg[t] = start_of[k] + rate_kg_s * s.time_s[t];
  }
  const SteModel m = BuildSteModel(ac, flights, o);
  ASSERT_EQ(m.layout[1].tie_to, 0);
  EXPECT_TRUE(m.layout[1].tie_burn_recorded);
  EXPECT_NEAR(m.layout[1].tie_burn_kg, start_of[1] - start_of[0], 1e-9);
  EXPECT_NEAR(m.layout[1].tie_burn_sd_kg, 0.02 * (start_of[1] - start_of[0]), 1e-9);
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(m.layout[k].burn_recorded);
    const size_t n = m.flights[k].size();
    EXPECT_NEAR(m.layout[k].burned_kg[n - 1], rate_kg_s * m.flights[k].time_s[n - 1], 1e-9);
    EXPECT_GT(m.layout[k].model_burn_kg, 0.0);  // still computed, for the comparison
  }
  // A step's mass is the flight's mass less the recorded burn.
  const std::vector<double>& x = m.program.initial();
  const double m0 = x[m.program.block(m.layout[0].mass_block).offset];
  const int mid = static_cast<int>(m.flights[0].size() / 2);
  EXPECT_NEAR(m.StepMass(x.data(), 0, mid), m0 - rate_kg_s * m.flights[0].time_s[mid], 1e-6);
  // A gap in the record (NaN) on either series: back to the model's tie.
  flights[1].fuel_used_obs_kg[3] = trajectory::kMissing;
  const SteModel g = BuildSteModel(ac, flights, o);
  EXPECT_FALSE(g.layout[1].tie_burn_recorded);
  EXPECT_FALSE(g.layout[1].burn_recorded);
  EXPECT_TRUE(g.layout[0].burn_recorded);
  EXPECT_NEAR(g.layout[1].tie_burn_sd_kg, 0.4 * g.layout[1].tie_burn_kg, 1e-9);
  // Without fuel burn the record is not used either.
  o.fuel_burn = false;
  flights[1].fuel_used_obs_kg[3] = 0.0;
  EXPECT_FALSE(BuildSteModel(ac, flights, o).layout[1].tie_burn_recorded);
}

TEST(IdleDescent, PhasesWithoutAThrustModelAreRefused) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  auto flights = ClimbAndDescent();
  flights[1].phase = trajectory::FlightPhase::kCruise;
  EXPECT_THROW(BuildSteModel(ac, flights, ModelOptions()), std::invalid_argument);
  flights[1].phase = trajectory::FlightPhase::kDescent;
  ModelOptions paper;
  paper.SetKind(ModelKind::kPaper);
  EXPECT_THROW(BuildSteModel(ac, flights, paper), std::invalid_argument);
}

// An idle descent at constant CAS, integrated at 1 s from a known polar,
// mass and idle thrust: the energy balance (T - D) = m (a + g VS / V) with
// a = (dV/dh) VS solved for VS at each point (midpoint rule), the thrust
// from the take-off formula of TurbofanThrust, not from the model's step.
// brake_dcd is added to C_D between brake_top_m and brake_bottom_m (speed brakes out).
trajectory::RawTrajectory IntegratedIdleDescent(const aircraft::AircraftSpec& ac, double cd0, double e,
                                                double mass_kg, double cas_mps, double brake_dcd = 0.0,
                                                double brake_top_m = 0.0, double brake_bottom_m = 0.0) {
  const physics::TurbofanThrust thrust = ac.MakeThrust(physics::ThrustForm::kSmooth);
  const double k = 1.0 / (M_PI * ac.aspect_ratio * e), g = 9.80665;
  auto tas = [&](double h) { return physics::CasToTas<physics::IsaAtmosphere>(cas_mps, h, 0.0); };
  auto rate = [&](double h) {
    const double v = tas(h), dv_dh = (tas(h + 1.0) - tas(h - 1.0)) / 2.0;
    const double qs = 0.5 * physics::IsaAtmosphere::Density(h, 0.0) * v * v * ac.wing_area_m2;
    double vs = -10.0;
    for (int it = 0; it < 20; ++it) {  // cos(gamma) in the lift: a fixed point in VS
      const double cos_g = std::sqrt(1.0 - (vs / v) * (vs / v));
      const double cl = mass_kg * g * cos_g / qs;
      const double brakes = (h <= brake_top_m && h >= brake_bottom_m) ? brake_dcd : 0.0;
      const double drag = qs * (cd0 + k * cl * cl + brakes);
      vs = (0.07 * thrust.Takeoff(v, h, 0.0) - drag) / (mass_kg * (dv_dh + g / v));
    }
    return vs;
  };
  trajectory::RawTrajectory raw;
  raw.file = "integrated_idle_descent";
  raw.typecode = ac.typecode;
  double h = 9500.0, t = 1.7e9;
  for (int i = 0; h > 3300.0; ++i, t += 1.0) {
    const double vs = rate(h);
    raw.line.push_back(i + 2);
    raw.time_s.push_back(t);
    raw.altitude_m.push_back(h);
    raw.tas_mps.push_back(tas(h));
    raw.groundspeed_mps.push_back(tas(h));
    raw.vertical_rate_mps.push_back(vs);
    raw.track_rad.push_back(1.0);
    raw.mass_kg.push_back(mass_kg);
    h += rate(h + 0.5 * vs) * 1.0;
  }
  return raw;
}

TEST(IdleDescent, MapOfAnIntegratedIdleDescentRecoversThePolar) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const double cd0 = 0.023, e = 0.74, mass = 62000.0;
  const trajectory::RawTrajectory raw = IntegratedIdleDescent(ac, cd0, e, mass, 290 * units::kKnot_mps);
  ASSERT_GT(raw.size(), 300u);
  trajectory::PreprocessOptions po;
  po.segment_start_s = raw.time_s.front();
  po.segment_end_s = raw.time_s.back();
  po.segment_name = "descent";
  trajectory::FlightSeries s = trajectory::Preprocess(raw, po);
  s.phase = trajectory::FlightPhase::kDescent;
  ASSERT_LT(s.vs_mps[s.size() / 2], -5.0);  // an idle descent: 1,000-3,000 ft/min down
  ModelOptions o;
  o.fuel_burn = false;
  o.idle_thrust.log_sd = 0.0;  // held at OpenAP's 7 %, the level it was integrated with
  o.e_prior_sd = 0.0;          // flat on [0.6, 1]: e from the descent alone
  SteModel m = BuildSteModel(ac, {s}, o);
  const fit::MapResult r = fit::FitMap(m, {});
  ASSERT_TRUE(r.converged) << r.termination;
  // C_L runs from about 0.45 at 9.5 km to 0.25 at 3.3 km, so the slope of C_D
  // in C_L^2 (k) is seen: e and C_D0 both come back (noise-free data: within
  // 2e-6 and 0.002 on this machine; the bounds leave room for the smoothing's
  // small bias on other compilers, not for a wrong thrust or lift).
  EXPECT_NEAR(r.cd0, cd0, 0.0002);
  EXPECT_NEAR(r.e, e, 0.01);
  EXPECT_NEAR(r.flight_mass_kg[0], mass, 0.005 * mass);
}

// Speed brakes out for 1,000 m of the descent: the MAP fit is pulled off the
// polar; the descent check finds the run, leaves its energy balance out and
// the refit is back on the truth.
TEST(IdleDescent, SpeedBrakesAreFoundAndCutOut) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const double cd0 = 0.023, e = 0.74, mass = 62000.0;
  const trajectory::RawTrajectory raw =
      IntegratedIdleDescent(ac, cd0, e, mass, 290 * units::kKnot_mps, 0.025, 7000.0, 6000.0);
  trajectory::PreprocessOptions po;
  po.segment_start_s = raw.time_s.front();
  po.segment_end_s = raw.time_s.back();
  trajectory::FlightSeries s = trajectory::Preprocess(raw, po);
  s.phase = trajectory::FlightPhase::kDescent;
  ModelOptions o;
  o.fuel_burn = false;
  o.idle_thrust.log_sd = 0.0;
  o.e_prior_sd = 0.0;
  SteModel m = BuildSteModel(ac, {s}, o);
  fit::MapResult r = fit::FitMap(m, {});
  ASSERT_TRUE(r.converged);
  const double biased = std::fabs(r.cd0 - cd0) + std::fabs(r.e - e) * 0.01;
  const double cd0_before = r.cd0, e_before = r.e;
  const fit::DescentCheck check = fit::CheckDescents(&m, &r, {});
  ASSERT_TRUE(check.refitted);
  ASSERT_EQ(check.cuts.size(), 1u);
  const fit::DescentCut& c = check.cuts[0];
  // The brakes were out from 7,000 m to 6,000 m: find those times in the raw rows.
  double t_top = 0, t_bottom = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    if (raw.altitude_m[i] > 7000.0) t_top = raw.time_s[i];
    if (raw.altitude_m[i] >= 6000.0) t_bottom = raw.time_s[i];
  }
  // The cut covers the brakes but for the smoothing window's blur at its ends (20 s).
  EXPECT_NEAR(c.start_s, t_top, 25.0);
  EXPECT_NEAR(c.end_s, t_bottom, 25.0);
  EXPECT_NEAR(c.mean_excess_cd, 0.025, 0.008);
  ASSERT_TRUE(r.converged);
  EXPECT_LT(std::fabs(r.cd0 - cd0) + std::fabs(r.e - e) * 0.01, 0.5 * biased);
  std::printf("speed brakes: C_D0 %.4f -> %.4f, e %.3f -> %.3f (truth %.4f, %.3f), %d steps cut\n", cd0_before, r.cd0,
              e_before, r.e, cd0, e, c.steps);
  EXPECT_NEAR(r.cd0, cd0, 0.0005);
  EXPECT_NEAR(r.e, e, 0.02);
  // A clean descent is left alone.
  const trajectory::RawTrajectory clean = IntegratedIdleDescent(ac, cd0, e, mass, 290 * units::kKnot_mps);
  trajectory::FlightSeries cs = trajectory::Preprocess(clean, po);
  cs.phase = trajectory::FlightPhase::kDescent;
  SteModel mc = BuildSteModel(ac, {cs}, o);
  fit::MapResult rc = fit::FitMap(mc, {});
  EXPECT_FALSE(fit::CheckDescents(&mc, &rc, {}).refitted);
}

}  // namespace
}  // namespace ste::model
