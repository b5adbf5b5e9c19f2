// The fused kinematic gradient equals the generic term-by-term program path
// (cost and every gradient entry), with and without vertical-rate and
// temperature observations and fuel burn, away from the MAP (where all terms
// contribute), and fails where the generic path fails.
#include "ste/model/kinematic_gradient.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>

#include "gradient_check_util.h"
#include "ste/model/effect_registry.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"

namespace ste::model {
namespace {

// Simulated A320 climbs preprocessed over 5,000-6,500 ft (a small model for dense checks).
std::vector<trajectory::FlightSeries> Flights(const sim::FleetOptions& fo) {
  return test_support::SimulatedA320Climbs(fo.n_flights, fo.seed, fo);
}

sim::FleetOptions A320Fleet(int n_flights, uint64_t seed) {
  sim::FleetOptions fo;
  fo.typecode = "A320";
  fo.n_flights = n_flights;
  fo.seed = seed;
  return fo;
}

SteModel Model(int n_flights, bool temperature, bool fuel_burn, bool drop_vs) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  sim::FleetOptions fo = A320Fleet(n_flights, 11);
  fo.base.obs.temperature = temperature;
  std::vector<trajectory::FlightSeries> flights = Flights(fo);
  if (drop_vs)  // some steps without a vertical-rate observation
    for (auto& f : flights)
      for (size_t t = 0; t < f.vs_obs_mps.size(); t += 3) f.vs_obs_mps[t] = std::nan("");
  ModelOptions mo;
  mo.fuel_burn = fuel_burn;
  return BuildSteModel(ac, flights, mo);
}

// `at`: values of blocks by name prefix ("dT." for every flight's), instead of a perturbation.
void ExpectSameAsProgram(const SteModel& m, unsigned seed, const std::map<std::string, double>& at = {}) {
  auto fused = KinematicFusedGradient::Create(m);
  ASSERT_NE(fused, nullptr);
  std::vector<double> x = m.program.initial();
  std::mt19937 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  // Perturb states by a few observation sigmas and the globals off their priors.
  for (const auto& b : m.program.blocks())
    for (int i = 0; i < b.size; ++i) {
      if (b.name == "polar") continue;
      x[b.offset + i] += (b.name.rfind("mass", 0) == 0 ? 3000.0 : (i == 0 ? 10.0 : 0.8)) * z(rng);
      for (const auto& [prefix, v] : at)
        if (b.name.rfind(prefix, 0) == 0) x[b.offset + i] = v + 0.01 * v * z(rng);
    }
  x[m.program.block(m.polar_block).offset] = 0.024;
  x[m.program.block(m.polar_block).offset + 1] = 0.91;
  const int n = m.program.num_parameters();
  std::vector<double> g_ref(n), g(n);
  double c_ref = 0.0, c, c_value;
  // The posterior's terms: the MAP-only Laplace volume is not part of it.
  ASSERT_TRUE(m.program.AccumulateTerms(x.data(), PosteriorTerms(m.program), &c_ref, g_ref.data()));
  ASSERT_TRUE(fused->CostAndGradient(x.data(), &c, g.data()));
  ASSERT_TRUE(fused->CostAndGradient(x.data(), &c_value, nullptr));
  EXPECT_NEAR(c, c_ref, 1e-12 * c_ref);
  EXPECT_NEAR(c_value, c_ref, 1e-12 * c_ref);
  double g_scale = 0;
  for (double v : g_ref) g_scale = std::max(g_scale, std::fabs(v));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(g[i], g_ref[i], 1e-11 * (std::fabs(g_ref[i]) + 1e-3 * g_scale)) << i;
}

TEST(KinematicFusedGradient, ThreadsGiveBitIdenticalResultsOverSeveralChunks) {
  const SteModel m = Model(60, false, true, false);
  ASSERT_GT(m.num_steps(), KinematicFusedGradient::kChunkSteps + 100);  // at least two chunks
  ExpectSameAsProgram(m, 4);
  auto fused = KinematicFusedGradient::Create(m);
  std::vector<double> x = m.program.initial();
  for (size_t i = 0; i < x.size(); i += 7) x[i] *= 1.0001;  // off the observations
  const int n = m.program.num_parameters();
  std::vector<double> g1(n), g;
  double c1, c;
  ASSERT_TRUE(fused->CostAndGradient(x.data(), &c1, g1.data()));
  for (int threads : {2, 3}) {
    fused->SetThreads(threads);
    g.assign(n, 0.0);
    ASSERT_TRUE(fused->CostAndGradient(x.data(), &c, g.data()));
    EXPECT_EQ(c, c1) << threads;  // same chunks, same order of the sums
    EXPECT_EQ(g, g1) << threads;
  }
}

TEST(KinematicFusedGradient, EqualsProgramPath) { ExpectSameAsProgram(Model(2, false, true, false), 1); }
TEST(KinematicFusedGradient, EqualsProgramPathWithTemperatureNoFuelBurn) {
  ExpectSameAsProgram(Model(1, true, false, false), 2);
}
// A warm day with the temperature recorded (the geometric climb-rate factor 1.05) and a
// roll column (load factors up to 1.15).
TEST(KinematicFusedGradient, EqualsProgramPathOnAWarmDayWithRoll) {
  sim::FleetOptions fo = A320Fleet(2, 12);
  fo.base.dT_K = 15.0;
  fo.base.obs.temperature = true;
  std::vector<trajectory::FlightSeries> flights = Flights(fo);
  for (auto& g : flights) {
    g.load_factor.resize(g.size());
    for (size_t t = 0; t < g.size(); ++t) g.load_factor[t] = 1.0 + 0.075 * (1.0 + std::sin(0.05 * t));
  }
  ExpectSameAsProgram(BuildSteModel(aircraft::AircraftDatabase::Builtin().Find("A320"), flights, {}), 4);
}

TEST(KinematicFusedGradient, EqualsProgramPathWithMissingVerticalRates) {
  ExpectSameAsProgram(Model(2, false, true, true), 3);
}

// A whole flight: a climb, and two series relabelled as idle descents of the
// same flight, their masses tied; the climb's level and the idle level both
// sampled, so both reach their own gradient entries.
TEST(KinematicFusedGradient, EqualsProgramPathWithIdleDescentsTiedToTheirClimb) {
  std::vector<trajectory::FlightSeries> flights = Flights(A320Fleet(3, 13));
  for (size_t i = 0; i < flights.size(); ++i) {
    flights[i].flight_key = "one flight";
    flights[i].t0_epoch_s += 3000.0 * i;
    if (i > 0) flights[i].phase = trajectory::FlightPhase::kDescent;
  }
  ModelOptions mo;
  mo.thrust_level.log_sd = 0.1;
  const SteModel m = BuildSteModel(aircraft::AircraftDatabase::Builtin().Find("A320"), flights, mo);
  ASSERT_GE(m.idle_level_block, 0);
  ASSERT_GE(m.thrust_level_block, 0);
  ExpectSameAsProgram(m, 5);
}

TEST(KinematicFusedGradient, NotUsedForOtherModels) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  SteModel base = Model(1, false, true, false);
  ModelOptions tied = base.options;
  tied.mass_model = MassModel::kTied;
  tied.mass_within_sd_kg = 500.0;
  EXPECT_EQ(KinematicFusedGradient::Create(BuildSteModel(ac, base.flights, tied)), nullptr);
  ModelOptions paper;
  paper.SetKind(ModelKind::kPaper);
  EXPECT_EQ(KinematicFusedGradient::Create(BuildSteModel(ac, base.flights, paper)), nullptr);
  // A wind replaces the speed observation of flights without airspeed: not the fused one.
  ModelOptions wind;
  wind.effects.Add(effects::Wind());
  std::vector<trajectory::FlightSeries> groundspeed = base.flights;
  for (auto& f : groundspeed) f.airspeed_source = trajectory::AirspeedSource::kGroundspeed;
  EXPECT_EQ(KinematicFusedGradient::Create(BuildSteModel(ac, groundspeed, wind)), nullptr);
}

// Every registered effect that acts on the step at once (each one's blocks in
// its own Jet slot, shared ones summed over chunks, the flights' dT in place),
// with a sampled thrust level: the fused gradient equals the program path.
TEST(KinematicFusedGradient, EqualsProgramPathWithEveryStepEffect) {
  SteModel base = Model(2, false, true, false);
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ModelOptions o;
  for (EffectId id : AllEffectIds())
    if (!id->observes_speed()) o.effects.Add(id);
  o.effects.config_alt_m = 5800 * 0.3048;  // inside the window: the flap step is differentiated
  const SteModel m = BuildSteModel(ac, base.flights, o);
  ASSERT_GE(m.thrust_level_block, 0);  // the thrust effect samples the level
  ExpectSameAsProgram(m, 7,
                      {{"thrust_factor", 0.93}, {"flap_dcd0", 0.012}, {"fuel_factor", 1.4}, {"critical_mach", 0.42},
                       {"dT.", 6.0}, {"thrust_level", 1.08}});
  // With two threads, the same bits.
  auto fused = KinematicFusedGradient::Create(m);
  std::vector<double> x = m.program.initial(), g1(x.size()), g2(x.size());
  double c1, c2;
  ASSERT_TRUE(fused->CostAndGradient(x.data(), &c1, g1.data()));
  fused->SetThreads(2);
  ASSERT_TRUE(fused->CostAndGradient(x.data(), &c2, g2.data()));
  EXPECT_EQ(c1, c2);
  EXPECT_EQ(g1, g2);
}

TEST(KinematicFusedGradient, FailsWhereTheProgramFails) {
  const SteModel m = Model(1, false, true, false);
  auto fused = KinematicFusedGradient::Create(m);
  std::vector<double> x = m.program.initial();
  x[m.program.block(m.layout[0].state_blocks[5]).offset + 1] = -5.0;  // negative airspeed
  std::vector<double> g(m.program.num_parameters());
  double c;
  EXPECT_FALSE(m.program.CostAndGradient(x.data(), &c, g.data()));
  EXPECT_FALSE(fused->CostAndGradient(x.data(), &c, g.data()));
  EXPECT_FALSE(fused->CostAndGradient(x.data(), &c, nullptr));
}

}  // namespace
}  // namespace ste::model

namespace ste::model {
namespace {

// A recorded mass adds one Normal term per flight on its mass block; the
// fused gradient takes it through the generic path and still equals it.
TEST(KinematicFusedGradient, EqualsProgramPathWithRecordedMass) {
  SteModel base = Model(2, false, true, false);
  std::vector<trajectory::FlightSeries> flights = base.flights;
  for (auto& f : flights) f.mass_obs_kg.assign(f.size(), 61000.0);
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ModelOptions with;
  const SteModel m = BuildSteModel(ac, flights, with);
  ModelOptions without;
  without.use_recorded_mass = false;
  EXPECT_EQ(m.program.terms().size(), BuildSteModel(ac, flights, without).program.terms().size() + flights.size());
  ExpectSameAsProgram(m, 3);
}

}  // namespace
}  // namespace ste::model

namespace ste::model {
namespace {

// A sampled thrust level is the eighth Jet slot of the fused gradient; its
// entry (and every other) equals the program path away from its prior mean.
TEST(KinematicFusedGradient, EqualsProgramPathWithSampledThrustLevel) {
  SteModel base = Model(2, false, true, false);
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ModelOptions o;
  o.thrust_level.mean = 1.2;
  o.thrust_level.log_sd = 0.1;
  SteModel m = BuildSteModel(ac, base.flights, o);
  ASSERT_GE(m.thrust_level_block, 0);
  m.program.mutable_initial()[m.program.block(m.thrust_level_block).offset] = 1.07;
  ExpectSameAsProgram(m, 5);
}

// With the wind's rate per step (TAS and groundspeed data), the fused drag
// terms take it as the program's do.
TEST(KinematicFusedGradient, EqualsProgramPathWithWindShear) {
  SteModel base = Model(2, false, true, false);
  std::vector<trajectory::FlightSeries> flights = base.flights;
  for (auto& f : flights) {
    f.wind_accel_mps2.resize(f.size());
    for (size_t t = 0; t < f.size(); ++t) f.wind_accel_mps2[t] = 0.03 * std::sin(0.05 * t);
  }
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ExpectSameAsProgram(BuildSteModel(ac, flights, ModelOptions{}), 6);
}

}  // namespace
}  // namespace ste::model
