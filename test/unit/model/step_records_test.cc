// The per-step output (SteModel::Steps, written to steps.csv) is the residual
// that was fitted: at every step with a Delta C_D term, delta_cd / sigma_cd
// equals the term's residual, with every effect on, with a sampled thrust
// level and with tied masses; and the columns the effects change (temperature,
// mass, thrust) carry them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "ste/model/effect_registry.h"
#include "ste/model/ste_model.h"
#include "ste/physics/atmosphere.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"
#include "ste/units.h"

namespace ste::model {
namespace {

// Two simulated A320 climbs over 5,000-6,500 ft, with a turn's track rate on
// part of each so that the bank effect has a load factor to use.
std::vector<trajectory::FlightSeries> Flights() {
  sim::FleetOptions fo;
  fo.typecode = "A320";
  fo.n_flights = 2;
  fo.seed = 21;
  std::vector<trajectory::FlightSeries> flights;
  for (const auto& f : sim::SimulateFleet(fo)) {
    trajectory::PreprocessOptions po;
    po.climb_floor_ft = 5000;
    po.climb_ceiling_ft = 6500;
    trajectory::FlightSeries s = trajectory::Preprocess(f.observed, po);
    s.track_rate_radps.assign(s.size(), 0.0);
    for (size_t t = s.size() / 3; t < 2 * s.size() / 3; ++t) s.track_rate_radps[t] = 0.03;  // a 20 deg bank
    flights.push_back(std::move(s));
  }
  return flights;
}

int BlockNamed(const SteModel& m, const std::string& name) {
  for (size_t b = 0; b < m.program.blocks().size(); ++b)
    if (m.program.block(static_cast<int>(b)).name == name) return static_cast<int>(b);
  return -1;
}

// The model's start point moved off the observations and the effect parameters
// off their prior means, so that every term of a step contributes.
std::vector<double> AwayFromStart(const SteModel& m) {
  std::vector<double> x = m.program.initial();
  std::mt19937 rng(5);
  std::normal_distribution<double> z(0.0, 1.0);
  for (const auto& b : m.program.blocks())
    if (b.name.rfind("state.", 0) == 0) {
      x[b.offset] += 5.0 * z(rng);
      x[b.offset + 1] += 0.5 * z(rng);
    }
  auto set = [&](const std::string& name, double value) {
    const int b = BlockNamed(m, name);
    if (b >= 0) x[m.program.block(b).offset] = value;
  };
  set("thrust_factor", 0.93);
  set("flap_dcd0", 0.004);
  set("fuel_factor", 1.4);
  set("critical_mach", 0.35);  // below the climb's Mach: the wave drag is on
  set("dT.1", 6.0);
  set("dT.2", -4.0);
  set("thrust_level", 1.12);
  return x;
}

// Every step with a Delta C_D term: the output's delta_cd, whitened as the
// term whitens it, is the term's residual at x; returns the steps checked.
int ExpectStepsAreFittedResiduals(const SteModel& m, const std::vector<double>& x) {
  int checked = 0, failed = 0;
  const double inv_sigma = 1.0 / m.options.sigma_cd;
  for (size_t f = 0; f < m.flights.size(); ++f) {
    const auto steps = m.Steps(x.data(), static_cast<int>(f));
    for (size_t t = 0; t < steps.size(); ++t) {
      const int term = m.layout[f].drag_terms[t];
      EXPECT_EQ(steps[t].has_drag_term, term >= 0);
      if (term < 0) continue;
      double r = NAN;
      if (!m.program.TermResiduals(term, x.data(), &r)) {
        ++failed;
        continue;
      }
      EXPECT_DOUBLE_EQ(steps[t].delta_cd * inv_sigma, r) << "flight " << f << " step " << t;
      EXPECT_DOUBLE_EQ(steps[t].mass_kg, m.StepMass(x.data(), static_cast<int>(f), static_cast<int>(t)));
      ++checked;
    }
  }
  EXPECT_EQ(failed, 0) << "terms that could not be evaluated at x";
  return checked;
}

TEST(SteModelSteps, AreTheFittedResidualWithEveryEffect) {
  ModelOptions o;
  EffectTerms& e = o.effects;
  for (EffectId id : AllEffectIds())  // every one that acts on a step (wind: on the groundspeed)
    if (id != effects::Wind()) e.Add(id);
  e.config_alt_m = 5800 * units::kFoot_m;  // inside the window: both sides of the flap step are checked
  const SteModel m = BuildSteModel(aircraft::AircraftDatabase::Builtin().Find("A320"), Flights(), o);
  ASSERT_GE(m.thrust_level_block, 0);
  const std::vector<double> x = AwayFromStart(m);
  EXPECT_GT(ExpectStepsAreFittedResiduals(m, x), 100);
  // The temperature column carries the fitted ISA deviation of each flight.
  for (int f = 0; f < 2; ++f) {
    const double dT = x[m.program.block(m.EffectBlockOf(effects::Temperature(), f)).offset];
    const auto steps = m.Steps(x.data(), f);
    for (size_t t = 0; t < steps.size(); t += 7)
      EXPECT_NEAR(steps[t].tau_K, physics::IsaAtmosphere::Temperature(steps[t].h_m, o.dT_K) + dT, 1e-9);
  }
}

TEST(SteModelSteps, AreTheFittedResidualWithoutEffects) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ModelOptions fixed;  // thrust level held (in the context)
  fixed.thrust_level.mean = 1.1;
  ModelOptions sampled = fixed;  // a sampled level: its own block
  sampled.thrust_level.log_sd = 0.05;
  ModelOptions tied;
  tied.mass_model = MassModel::kTied;
  tied.mass_within_sd_kg = 200.0;
  for (const ModelOptions& o : {fixed, sampled, tied}) {
    const SteModel m = BuildSteModel(ac, Flights(), o);
    const std::vector<double> x = AwayFromStart(m);
    EXPECT_GT(ExpectStepsAreFittedResiduals(m, x), 100);
  }
}

// The thrust column is the thrust of the fit: the level and a derate multiply it.
TEST(SteModelSteps, ThrustCarriesTheLevelAndTheDerate) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  ModelOptions plain;
  ModelOptions derated;
  derated.effects.Add(effects::Derate());
  derated.thrust_level.mean = 1.1;
  derated.thrust_level.log_sd = 0.05;
  const SteModel a = BuildSteModel(ac, Flights(), plain), b = BuildSteModel(ac, Flights(), derated);
  std::vector<double> xb = b.program.initial();
  xb[b.program.block(b.EffectBlockOf(effects::Derate())).offset] = 0.9;
  xb[b.program.block(b.thrust_level_block).offset] = 1.15;
  // Both start on the same observed states and the same mass.
  std::vector<double> xa = a.program.initial();
  const auto sa = a.Steps(xa.data(), 0), sb = b.Steps(xb.data(), 0);
  ASSERT_EQ(sa.size(), sb.size());
  for (size_t t = 1; t + 1 < sa.size(); t += 5) EXPECT_NEAR(sb[t].thrust_N / sa[t].thrust_N, 0.9 * 1.15, 1e-12);
}

}  // namespace
}  // namespace ste::model
