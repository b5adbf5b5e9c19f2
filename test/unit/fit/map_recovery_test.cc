// MAP recovery of known parameters from simulated ADS-B climbs (ste::sim:
// point-mass energy integration with exact OpenAP thrust, ADS-B quantisation
// and noise), and what the NLopt global start does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "ste/fit/map_fit.h"
#include "ste/fit/pipeline.h"
#include "ste/fit/report.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"

namespace ste::fit {
namespace {

struct SimSet {
  aircraft::AircraftSpec ac;
  std::vector<trajectory::FlightSeries> flights;
  std::vector<double> mean_mass_kg;  // true mass averaged over each flight's window
};

SimSet Simulate(const std::string& type, int n, uint64_t seed, double cd0, double e,
                const std::function<void(sim::FleetOptions*)>& configure = {}) {
  SimSet s;
  s.ac = aircraft::AircraftDatabase::Builtin().Find(type);
  sim::FleetOptions fo;
  fo.typecode = type;
  fo.n_flights = n;
  fo.seed = seed;
  fo.cd0 = cd0;
  fo.oswald_e = e;
  if (configure) configure(&fo);
  for (const auto& f : sim::SimulateFleet(s.ac, fo)) {
    s.flights.push_back(trajectory::Preprocess(f.observed, {}));
    s.mean_mass_kg.push_back(std::accumulate(f.mass_at_obs_kg.begin(), f.mass_at_obs_kg.end(), 0.0) /
                             f.mass_at_obs_kg.size());
  }
  return s;
}

// C_D0 and every flight's mass within 4 Laplace sd of the truth (a 1-in-15,000 miss if
// the Laplace sd were exact), with a floor of 5 % of the value for the model error of a
// 1 s grid and 20 s smoothing.
void ExpectCd0AndMassesRecovered(const MapResult& r, const SimSet& s, double true_cd0) {
  EXPECT_NEAR(r.cd0, true_cd0, std::max(4 * r.laplace.cd0_sd, 0.05 * true_cd0)) << "sd " << r.laplace.cd0_sd;
  for (size_t f = 0; f < s.flights.size(); ++f) {
    const double sd = r.laplace.flight_mass_sd_kg[f];
    EXPECT_NEAR(r.flight_mass_kg[f], s.mean_mass_kg[f], std::max(4 * sd, 0.05 * s.mean_mass_kg[f]))
        << "flight " << f << " sd " << sd;
  }
}

TEST(MapRecovery, KinematicModelRecoversCd0AndMassOfFiveB744Flights) {
  const SimSet s = Simulate("B744", 5, 11, 0.025, 0.92);
  model::ModelOptions mo;  // kinematic, the default
  model::SteModel m = model::BuildSteModel(s.ac, s.flights, mo);
  const MapResult r = FitMap(m, {});
  ASSERT_TRUE(r.converged) << r.termination;
  ASSERT_TRUE(r.laplace.ok) << r.laplace.message;
  ExpectCd0AndMassesRecovered(r, s, 0.025);
  // e is weakly identified in a 3,000-10,000 ft climb: only its prior range is asserted.
  EXPECT_GE(r.e, mo.e_min);
  EXPECT_LE(r.e, mo.e_max);
}

TEST(MapRecovery, KinematicModelRecoversSmallTypeToo) {
  const SimSet s = Simulate("E190", 3, 5, 0.020, 0.88);
  model::SteModel m = model::BuildSteModel(s.ac, s.flights, {});
  const MapResult r = FitMap(m, {});
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.cd0, 0.020, std::max(4 * r.laplace.cd0_sd, 0.05 * 0.020)) << "sd " << r.laplace.cd0_sd;
}

// A warm day (ISA + 20 K) with the temperature recorded: the aircraft climbs 7 % faster
// than its pressure altitude shows. Recovery holds with the model's geometric climb rate
// (the term itself is checked exactly in SimulatorConsistency; in a recovery of three
// flights its effect on the masses is within their Laplace sd).
TEST(MapRecovery, WarmDayWithTheTemperatureRecorded) {
  const SimSet s = Simulate("A320", 3, 21, 0.022, 0.80, [](sim::FleetOptions* fo) {
    fo->base.dT_K = 20.0;
    fo->base.obs.temperature = true;
  });
  for (const auto& f : s.flights) ASSERT_FALSE(f.temperature_obs_K.empty());
  model::SteModel m = model::BuildSteModel(s.ac, s.flights, {});
  const MapResult r = FitMap(m, {});
  ASSERT_TRUE(r.converged) << r.termination;
  ASSERT_TRUE(r.laplace.ok) << r.laplace.message;
  ExpectCd0AndMassesRecovered(r, s, 0.022);
}

// A 25 deg turn of two minutes in each climb with the roll recorded: the lift carries
// the load factor 1.10, and a fit that knows it recovers C_D0 better than one that
// reads the turn as wings level (its induced drag looks like extra C_D0 or mass).
TEST(MapRecovery, BankedTurnWithTheRollRecorded) {
  const SimSet s = Simulate("A320", 3, 23, 0.022, 0.80, [](sim::FleetOptions* fo) {
    fo->base.effects.bank_rad = 25.0 * M_PI / 180.0;
    fo->base.effects.bank_duration_s = 120.0;
    fo->base.obs.roll = true;
  });
  std::vector<trajectory::FlightSeries> level = s.flights;
  for (auto& f : level) {
    ASSERT_FALSE(f.load_factor.empty());
    EXPECT_NEAR(*std::max_element(f.load_factor.begin(), f.load_factor.end()), 1.0 / std::cos(25.0 * M_PI / 180),
                0.005);
    f.load_factor.clear();
  }
  MapOptions o;
  o.compute_covariance = false;
  model::SteModel with_roll = model::BuildSteModel(s.ac, s.flights, {});
  model::SteModel wings_level = model::BuildSteModel(s.ac, level, {});
  const MapResult r = FitMap(with_roll, o), r_level = FitMap(wings_level, o);
  ASSERT_TRUE(r.converged && r_level.converged);
  EXPECT_NEAR(r.cd0, 0.022, 0.05 * 0.022);
  EXPECT_LT(std::fabs(r.cd0 - 0.022), std::fabs(r_level.cd0 - 0.022));
}

TEST(MapRecovery, PaperModelIsBiasedWhereKinematicIsNot) {
  // The errors-in-variables trap: independent latent accelerations with
  // sigma_a = 0.5 m/s^2 let each step absorb Delta C_D; measured here as a
  // larger C_D0 error than the kinematic model's on the same flights.
  const SimSet s = Simulate("B744", 5, 11, 0.025, 0.92);
  model::ModelOptions paper;
  paper.SetKind(model::ModelKind::kPaper);
  model::SteModel mp = model::BuildSteModel(s.ac, s.flights, paper);
  model::SteModel mk = model::BuildSteModel(s.ac, s.flights, {});
  MapOptions o;
  o.compute_covariance = false;
  const double err_paper = std::fabs(FitMap(mp, o).cd0 - 0.025), err_kin = std::fabs(FitMap(mk, o).cd0 - 0.025);
  EXPECT_GT(err_paper, 2 * err_kin) << "paper " << err_paper << " kinematic " << err_kin;
}

TEST(GlobalStart, NeverWorsensTheMapAndRescuesAPoorStart) {
  const SimSet s = Simulate("A320", 2, 2, 0.022, 0.9);
  model::SteModel m = model::BuildSteModel(s.ac, s.flights, {});
  // A poor start: C_D0 at 0.3 and every mass at OEW.
  auto& x0 = m.program.mutable_initial();
  x0[m.program.block(m.polar_block).offset] = 0.3;
  for (const auto& lay : m.layout) x0[m.program.block(lay.mass_block).offset] = m.aircraft.oew_kg;
  MapOptions never, always;
  never.global_start = GlobalStart::kNever;
  always.global_start = GlobalStart::kAlways;
  never.compute_covariance = always.compute_covariance = false;
  const MapResult a = FitMap(m, always), n = FitMap(m, never);
  ASSERT_TRUE(a.global_start_used);
  EXPECT_LE(a.cost, n.cost * (1 + 1e-9));
  // Both reach the same basin here (the problem is near-quadratic in C_D0 and
  // mass once the states are set); the global start matters where the local
  // solve stops on a bound, which kAuto detects.
  EXPECT_NEAR(a.cd0, n.cd0, 1e-3);
}

}  // namespace
}  // namespace ste::fit

namespace ste::fit {
namespace {

// With e on a bound of its prior (the rule on real climbs), Ceres' projected
// steps stall and a plain local solve stops at a cost that depends on where it
// started. The active-set re-solve (SolveLocal) holds the active bounds and
// finishes the others, and a solve ending on one bound of e is restarted from
// the other (the B744 climb's profile in e falls towards both): from masses
// spread over the whole prior range, with and without the global start, the MAP
// cost agrees to the solver's tolerance.
TEST(MapActiveSet, OneOptimumFromAnyStartWithEOnItsBound) {
  for (const char* file : {"/data/examples/B744_7c4779_202007220528_climb.csv", "/data/examples/A319_3944e4_202110071409_climb.csv"}) {
    SCOPED_TRACE(file);
    FitRequest req;
    req.inputs = {std::string(STE_SOURCE_DIR) + file};
    req.model.use_recorded_mass = false;
    req.model.UsePaperEPrior();  // flat: these climbs' e goes to a bound
    const LoadResult loaded = LoadFlights(req);
    ASSERT_TRUE(loaded.flights.at(0).usable) << loaded.flights[0].error;
    const TypeFit tf = FitType(loaded, GroupByType(loaded).at(0), req);
    const aircraft::MassPrior p = tf.aircraft.mass_prior();
    double lo = INFINITY, hi = -INFINITY;
    for (double fraction : {0.1, 0.5, 0.9}) {
      for (GlobalStart gs : {GlobalStart::kNever, GlobalStart::kAlways}) {
        model::SteModel m = tf.model;
        m.program.mutable_initial()[m.program.block(m.layout[0].mass_block).offset] =
            p.lower_kg + fraction * (p.upper_kg - p.lower_kg);
        MapOptions o;
        o.global_start = gs;
        o.compute_covariance = false;
        const MapResult r = FitMap(m, o);
        EXPECT_TRUE(r.converged) << fraction;
        EXPECT_TRUE(r.e_on_prior_bound) << "the case this test is about";
        lo = std::min(lo, r.cost), hi = std::max(hi, r.cost);
      }
    }
    // Function tolerance 1e-9 relative; 1e-6 leaves room for the last steps.
    EXPECT_LT(hi - lo, 1e-6 * lo) << "costs " << lo << " to " << hi;
  }
}

}  // namespace
}  // namespace ste::fit

namespace ste::fit {
namespace {

TEST(MapFailure, NamesTheFlightAndStepThatCannotBeEvaluated) {
  SimSet s = Simulate("A320", 1, 4, 0.022, 0.9);
  s.flights[0].tas_mps[17] = -5.0;  // a non-physical starting state at step 18 (counted from 1)
  s.flights[0].tas_obs_mps[17] = -5.0;
  model::SteModel m = model::BuildSteModel(s.ac, s.flights, {});
  MapOptions o;
  o.compute_covariance = false;
  o.global_start = GlobalStart::kNever;
  const MapResult r = FitMap(m, o);
  bool named = false;
  for (const auto& w : r.warnings)
    named |= w.code == FindingCode::kStartNotEvaluable && w.message.find("step 18 ") != std::string::npos;
  EXPECT_TRUE(named) << (r.warnings.empty() ? "no warning" : r.warnings[0].message);
  EXPECT_TRUE(std::isnan(r.initial_cost));
}

}  // namespace
}  // namespace ste::fit

namespace ste::fit {
namespace {

// A solve cut short by its iteration limit is usable but not converged, and
// says so; a converged solve does not.
TEST(MapFailure, SolverStoppedBeforeConvergenceIsReported) {
  SimSet s = Simulate("A320", 1, 4, 0.022, 0.9);
  model::SteModel m = model::BuildSteModel(s.ac, s.flights, {});
  MapOptions o;
  o.compute_covariance = false;
  o.global_start = GlobalStart::kNever;
  o.max_iterations = 1;
  const MapResult cut = FitMap(m, o);
  auto says_stopped = [](const MapResult& r) {
    return Contains(r.warnings, FindingCode::kSolverNotConverged);
  };
  EXPECT_FALSE(cut.converged);
  EXPECT_TRUE(says_stopped(cut));
  o.max_iterations = 500;
  const MapResult full = FitMap(m, o);
  EXPECT_TRUE(full.converged);
  EXPECT_FALSE(says_stopped(full));
}

// The MAP of e on a bound of its prior is flagged, and the human summary then
// gives no Laplace sd for e or k (it would not describe the data).
TEST(MapFailure, EOnItsBoundHasNoLaplaceSdInTheSummary) {
  FitRequest req;
  req.model.UsePaperEPrior();  // flat: the climb's e goes to a bound
  req.inputs = {std::string(STE_SOURCE_DIR) + "/data/examples/B744_7c4779_202007220528_climb.csv"};
  const LoadResult loaded = LoadFlights(req);
  ASSERT_TRUE(loaded.flights.at(0).usable) << loaded.flights[0].error;
  const TypeFit f = FitType(loaded, GroupByType(loaded).at(0), req);
  const auto& o = f.model.options;
  const bool at_bound = std::min(f.map.e - o.e_min, o.e_max - f.map.e) < 1e-3 * (o.e_max - o.e_min);
  EXPECT_EQ(f.map.e_on_prior_bound, at_bound);
  ASSERT_TRUE(f.map.e_on_prior_bound) << "this climb's MAP of e is expected on a bound (e " << f.map.e << ")";
  const std::string text = HumanSummary(loaded, f, nullptr);
  const size_t line = text.find("  e    = ");
  ASSERT_NE(line, std::string::npos);
  const std::string e_line = text.substr(line, text.find('\n', line) - line);
  EXPECT_EQ(e_line.find("+-"), std::string::npos) << e_line;
  EXPECT_NE(e_line.find("bound"), std::string::npos) << e_line;
}

}  // namespace
}  // namespace ste::fit
