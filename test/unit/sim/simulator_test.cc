// Tests of the forward climb simulator: physics checked against the library's physics
// functions and hand formulas evaluated on the truth series (not the simulator's internals).
#include "ste/sim/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <cstdio>
#include <numeric>
#include <set>

#include "ste/aircraft/aircraft_db.h"
#include "ste/physics/atmosphere.h"
#include "ste/physics/constants.h"
#include "ste/physics/drag_polar.h"
#include "ste/physics/thrust.h"
#include "ste/units.h"
#include "test_util.h"

namespace ste::sim {
namespace {

using physics::IsaAtmosphere;
using physics::kG0_mps2;
using units::kDeg_rad;
using units::kFoot_m;
using units::kFootPerMinute_mps;
using units::kKnot_mps;

const aircraft::AircraftSpec& B744() {
  static const aircraft::AircraftSpec ac = aircraft::AircraftDatabase::Builtin().Find("B744");
  return ac;
}

SimOptions BaseOptions() {
  SimOptions o;
  o.typecode = "B744";
  o.cd0 = 0.021;
  o.oswald_e = 0.816;
  o.mass_kg = 300000.0;
  o.seed = 42;
  return o;
}

// Options for exact comparisons: no observation noise, no quantisation.
SimOptions CleanObs(SimOptions o) {
  o.obs.quantise = false;
  o.obs.sigma_altitude_ft = o.obs.sigma_groundspeed_kt = o.obs.sigma_vertical_rate_fpm = 0;
  o.obs.sigma_track_deg = o.obs.sigma_position_m = o.obs.sigma_tas_kt = o.obs.sigma_temperature_K = 0;
  return o;
}

Effects Parse(std::initializer_list<const char*> specs) {
  Effects e;
  for (const char* s : specs) {
    std::string why;
    EXPECT_TRUE(ParseEffect(s, &e, &why)) << why;
  }
  return e;
}

// Linear interpolation of y(x) for increasing x.
double Interp(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  auto it = std::lower_bound(x.begin(), x.end(), xq);
  if (it == x.begin()) return y.front();
  if (it == x.end()) return y.back();
  const size_t i = static_cast<size_t>(it - x.begin());
  const double w = (xq - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + w * (y[i] - y[i - 1]);
}

bool IsHold(const SimulatedFlight& f, size_t i) {
  return f.schedule.segments[f.truth.segment[i]].kind == SpeedSegmentKind::kHoldCas;
}
// Grid points whose neighbours are in the same segment and flap state (derivatives smooth there).
bool Interior(const SimulatedFlight& f, size_t i) {
  const auto& t = f.truth;
  if (i == 0 || i + 1 >= t.size()) return false;
  return t.segment[i - 1] == t.segment[i] && t.segment[i + 1] == t.segment[i] && t.cd0[i - 1] == t.cd0[i + 1] &&
         t.bank_rad[i - 1] == t.bank_rad[i] && t.bank_rad[i + 1] == t.bank_rad[i];
}

// Energy-balance residual, with T and D recomputed from the library physics.
struct Balance {
  double max_rel = 0;     // instantaneous, with the truth a and VS
  double max_rel_fd = 0;  // with a, VS from central differences of the integrated V, z
};
Balance CheckBalance(const SimulatedFlight& f, const aircraft::AircraftSpec& ac) {
  const auto& t = f.truth;
  const auto& o = f.options;
  const auto thrust = ac.MakeThrust(physics::ThrustForm::kExact);
  const double k = physics::InducedDragFactor(o.oswald_e, ac.aspect_ratio);
  const double dT = o.dT_K + o.effects.temperature_dT_K;
  const double tf = o.thrust_factor * (1.0 - o.effects.derate);
  const double dt = o.integration_dt_s;
  Balance b;
  for (size_t i = 0; i < t.size(); ++i) {
    const double h = t.altitude_m[i], v = t.tas_mps[i], m = t.mass_kg[i];
    const bool flaps = o.effects.config_dcd0 != 0 && h < o.effects.config_retract_alt_m;
    const double cd0 = o.cd0 + (flaps ? o.effects.config_dcd0 : 0.0);
    const double kk = k * (flaps ? o.effects.config_k_factor : 1.0);
    const double rho = IsaAtmosphere::Density(h, dT);
    const double qs = physics::DynamicPressureArea(rho, v, ac.wing_area_m2);
    const double n = 1.0 / std::cos(t.bank_rad[i]);
    const double cl = n * physics::LiftCoefficient(m, t.gamma_rad[i], qs);
    const double drag = qs * physics::PolarDragCoefficient(cd0, kk, cl);
    const double thr = tf * thrust.Climb(v, h, t.vs_mps[i], dT);
    const double scale = thr * v;
    const double r = (thr - drag) * v - m * v * (t.accel_mps2[i] + t.wind_accel_mps2[i]) - m * kG0_mps2 * t.vs_mps[i];
    b.max_rel = std::max(b.max_rel, std::fabs(r) / scale);
    // gamma is asin(VS / V)
    EXPECT_NEAR(std::sin(t.gamma_rad[i]), t.vs_mps[i] / v, 1e-12);
    if (Interior(f, i)) {
      const double a_fd = (t.tas_mps[i + 1] - t.tas_mps[i - 1]) / (2 * dt);
      const double vs_fd = (t.height_m[i + 1] - t.height_m[i - 1]) / (2 * dt);
      const double r_fd = (thr - drag) * v - m * v * (a_fd + t.wind_accel_mps2[i]) - m * kG0_mps2 * vs_fd;
      b.max_rel_fd = std::max(b.max_rel_fd, std::fabs(r_fd) / scale);
    }
  }
  return b;
}

TEST(SimulatorTest, EnergyBalanceHoldsAtEveryStep) {
  const SimulatedFlight f = SimulateClimb(B744(), BaseOptions());
  ASSERT_GT(f.truth.size(), 1000u);
  const Balance b = CheckBalance(f, B744());
  std::printf("energy balance, no effects: max |residual| / (T V) = %.3g (truth a, VS), %.3g (finite differences)\n",
              b.max_rel, b.max_rel_fd);
  EXPECT_LT(b.max_rel, 1e-10);
  EXPECT_LT(b.max_rel_fd, 1e-5);
  // Start and end as asked; reaches end altitude.
  EXPECT_DOUBLE_EQ(f.truth.altitude_m.front(), 1500 * kFoot_m);
  EXPECT_GT(f.truth.altitude_m.back(), 11500 * kFoot_m);
  EXPECT_LT(f.truth.altitude_m[f.truth.size() - 2], 11500 * kFoot_m);
}

TEST(SimulatorTest, EnergyBalanceHoldsWithAllEffects) {
  SimOptions o = BaseOptions();
  o.effects = Parse({"wind=30", "temperature=12", "derate=0.1", "bank=20", "config=0.02", "fuelburn=1"});
  o.dT_K = -5;
  const SimulatedFlight f = SimulateClimb(B744(), o);
  const Balance b = CheckBalance(f, B744());
  std::printf("energy balance, all effects: max |residual| / (T V) = %.3g (truth a, VS), %.3g (finite differences)\n",
              b.max_rel, b.max_rel_fd);
  EXPECT_LT(b.max_rel, 1e-10);
  EXPECT_LT(b.max_rel_fd, 1e-5);
}

// Drag-coefficient noise: C_D - (C_D0 + k C_L^2) is held over each interval,
// has the asked sd (a chi-square bound on the interval values) and mean 0, and
// is the same for the same seed; without it C_D is the polar's.
TEST(SimulatorTest, DragCoefficientNoiseIsHeldPerIntervalWithTheAskedSd) {
  SimOptions o = BaseOptions();
  o.cd_noise_sd = 0.005;
  o.cd_noise_interval_s = 1.0;
  const SimulatedFlight f = SimulateClimb(B744(), o);
  const TruthSeries& t = f.truth;
  std::map<long, double> per_interval;  // interval index -> noise
  for (size_t i = 0; i < t.size(); ++i) {
    const double eps = t.cd[i] - physics::PolarDragCoefficient(t.cd0[i], t.k[i], t.cl[i]);
    const long j = static_cast<long>(std::floor((t.time_s[i] - t.time_s[0]) / o.cd_noise_interval_s + 1e-9));
    auto it = per_interval.find(j);
    if (it == per_interval.end()) {
      per_interval[j] = eps;
    } else {
      EXPECT_NEAR(eps, it->second, 1e-15) << "step " << i;  // held within its interval
    }
  }
  const int n = static_cast<int>(per_interval.size());
  ASSERT_GT(n, 300);
  double sum = 0, sum2 = 0;
  for (const auto& [j, eps] : per_interval) {
    sum += eps;
    sum2 += eps * eps;
  }
  // sum2 / sd^2 ~ chi-square(n): within +-4 of its sd sqrt(2n); the mean within 4 sd / sqrt(n).
  EXPECT_NEAR(sum2 / (o.cd_noise_sd * o.cd_noise_sd), n, 4 * std::sqrt(2.0 * n));
  EXPECT_NEAR(sum / n, 0.0, 4 * o.cd_noise_sd / std::sqrt(n));
  const SimulatedFlight g = SimulateClimb(B744(), o);
  EXPECT_EQ(g.truth.cd, t.cd);
  o.cd_noise_sd = 0.0;
  const SimulatedFlight quiet = SimulateClimb(B744(), o);
  for (size_t i = 0; i < quiet.truth.size(); ++i)
    EXPECT_EQ(quiet.truth.cd[i], physics::PolarDragCoefficient(quiet.truth.cd0[i], quiet.truth.k[i], quiet.truth.cl[i]));
  o.cd_noise_sd = -0.1;
  std::string why;
  EXPECT_FALSE(o.Validate(&why));
}

// A drag-noise draw that puts the drag above the thrust where the excess is
// small (the acceleration after FL100 of a heavy A320) sinks the aircraft for
// that interval instead of ending the flight; the truth's energy balance,
// noise included, holds there too. Without noise the same flight climbs.
TEST(SimulatorTest, DragNoiseMaySinkTheClimbForAnInterval) {
  FleetOptions fo;
  fo.typecode = "A320";
  fo.n_flights = 1;
  fo.seed = 5;
  fo.cd0 = 0.025;
  fo.oswald_e = 0.8;
  fo.mass_min_kg = fo.mass_max_kg = 70000;
  fo.base.cd_noise_sd = 0.005;
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const SimulatedFlight f = SimulateFleetFlight(ac, fo, 0);
  const TruthSeries& t = f.truth;
  const physics::TurbofanThrust thrust = ac.MakeThrust(physics::ThrustForm::kExact);
  int sinking = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t.vs_mps[i] >= 0) continue;
    ++sinking;
    const double v = t.tas_mps[i], drag = t.drag_N[i];
    EXPECT_NEAR(t.thrust_N[i], thrust.Climb(v, t.altitude_m[i], t.vs_mps[i], 0.0), 1e-6 * t.thrust_N[i]);
    EXPECT_LT(t.thrust_N[i], drag);  // it sinks because the drag exceeds the thrust
    const double r = (t.thrust_N[i] - drag) * v - t.mass_kg[i] * v * t.accel_mps2[i] -
                     t.mass_kg[i] * physics::kG0_mps2 * t.vs_mps[i];
    EXPECT_LT(std::fabs(r), 1e-8 * drag * v);
  }
  EXPECT_GT(sinking, 0);
  EXPECT_GT(t.altitude_m.back(), fo.base.end_alt_ft * kFoot_m);
  fo.base.cd_noise_sd = 0.0;
  const SimulatedFlight quiet = SimulateFleetFlight(ac, fo, 0);
  for (double vs : quiet.truth.vs_mps) EXPECT_GT(vs, 0.0);
}

TEST(SimulatorTest, ConstantCasSegmentsHoldCasAndTasGrowsWithAltitude) {
  const SimulatedFlight f = SimulateClimb(B744(), BaseOptions());
  const auto& t = f.truth;
  double max_dev = 0;
  int n_hold = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (!IsHold(f, i)) continue;
    ++n_hold;
    const double cas = f.schedule.segments[t.segment[i]].cas_mps;
    max_dev = std::max(max_dev, std::fabs(t.cas_mps[i] - cas));
    // Independent CAS from the truth TAS and the library conversion.
    EXPECT_NEAR(physics::TasToCas<IsaAtmosphere>(t.tas_mps[i], t.altitude_m[i], 0.0), cas, 1e-9);
    if (i > 0 && t.segment[i - 1] == t.segment[i]) {
      EXPECT_GT(t.tas_mps[i], t.tas_mps[i - 1]);  // TAS rises as density falls
      EXPECT_GT(t.accel_mps2[i], 0.0);
    }
  }
  std::printf("CAS hold: %d points, max |CAS - schedule| = %.3g m/s\n", n_hold, max_dev);
  EXPECT_GT(n_hold, 1000);
  EXPECT_LT(max_dev, 1e-9);
  // Hand reference: 250 kt CAS at 10 000 ft ISA is about 288 kt TAS (incompressible estimate
  // 250 sqrt(rho0 / rho) = 250 * 1.1637 = 290.9 kt, compressibility takes off ~2.5 kt).
  const double tas10 = Interp(t.altitude_m, t.tas_mps, 9999.0 * kFoot_m) / kKnot_mps;
  EXPECT_NEAR(tas10, 288.3, 1.0);
  // The acceleration segments end exactly at their target CAS.
  for (size_t i = 1; i < t.size(); ++i) {
    if (t.segment[i] != t.segment[i - 1] && IsHold(f, i)) {
      EXPECT_NEAR(t.cas_mps[i], f.schedule.segments[t.segment[i]].cas_mps, 1e-9);
    }
  }
}

TEST(SimulatorTest, DefaultScheduleIsRealistic) {
  const SimulatedFlight f = SimulateClimb(B744(), BaseOptions());
  const auto& t = f.truth;
  // Acceleration from 185 to 250 kt starts at 3000 ft and ends below 6000 ft.
  double h_acc_end = 0;
  for (size_t i = 1; i < t.size(); ++i)
    if (t.segment[i] == 2 && t.segment[i - 1] == 1) h_acc_end = t.altitude_m[i] / kFoot_m;
  std::printf("default schedule, B744 300 t: 185->250 kt acceleration ends at %.0f ft, climb %.0f s\n", h_acc_end,
              t.time_s.back() - t.time_s.front());
  EXPECT_GT(h_acc_end, 3300);
  EXPECT_LT(h_acc_end, 6000);
  // Climb rates of a heavy jet at max climb thrust: 1000-4000 ft/min.
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_GT(t.hdot_mps[i] / kFootPerMinute_mps, 500);
    EXPECT_LT(t.hdot_mps[i] / kFootPerMinute_mps, 4500);
  }
}

TEST(SimulatorTest, Determinism) {
  auto same = [](const trajectory::RawTrajectory& a, const trajectory::RawTrajectory& b) {
    auto eq = [](const std::vector<double>& x, const std::vector<double>& y) {
      if (x.size() != y.size()) return false;
      for (size_t i = 0; i < x.size(); ++i)
        if (!(x[i] == y[i] || (std::isnan(x[i]) && std::isnan(y[i])))) return false;
      return true;
    };
    return eq(a.time_s, b.time_s) && eq(a.altitude_m, b.altitude_m) && eq(a.groundspeed_mps, b.groundspeed_mps) &&
           eq(a.vertical_rate_mps, b.vertical_rate_mps) && eq(a.track_rad, b.track_rad) &&
           eq(a.latitude_deg, b.latitude_deg) && eq(a.longitude_deg, b.longitude_deg) && a.icao24 == b.icao24 &&
           a.callsign == b.callsign && a.typecode == b.typecode && a.line == b.line;
  };
  const SimulatedFlight a = SimulateClimb(B744(), BaseOptions());
  const SimulatedFlight b = SimulateClimb(B744(), BaseOptions());
  EXPECT_TRUE(same(a.observed, b.observed));
  SimOptions o = BaseOptions();
  o.seed = 43;
  const SimulatedFlight c = SimulateClimb(B744(), o);
  EXPECT_FALSE(same(a.observed, c.observed));

  FleetOptions fo;
  fo.typecode = "B744";
  fo.seed = 7;
  fo.n_flights = 3;
  const auto f3 = SimulateFleet(fo);
  fo.n_flights = 10;
  const auto f10 = SimulateFleet(fo);
  ASSERT_EQ(f3.size(), 3u);
  ASSERT_EQ(f10.size(), 10u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(same(f3[i].observed, f10[i].observed)) << "flight " << i;
    EXPECT_EQ(f3[i].truth.mass_kg, f10[i].truth.mass_kg);
  }
  // Flights differ from each other, masses lie in the default range, the polar is the same.
  double lo, hi;
  DefaultMassRange(B744(), &lo, &hi);
  EXPECT_DOUBLE_EQ(lo, 182400 + 0.3 * (396800 - 182400));
  for (const auto& f : f10) {
    EXPECT_GE(f.options.mass_kg, lo);
    EXPECT_LE(f.options.mass_kg, hi);
    EXPECT_EQ(f.options.cd0, B744().openap_cd0);
    EXPECT_EQ(f.options.oswald_e, B744().openap_e);
  }
  std::set<std::string> addresses;
  for (const auto& f : f10) addresses.insert(f.options.icao24);
  EXPECT_EQ(addresses.size(), f10.size());
  EXPECT_NE(f10[0].options.mass_kg, f10[1].options.mass_kg);
  EXPECT_NE(f10[0].schedule.initial_cas_mps, f10[1].schedule.initial_cas_mps);
}

// ste_sim's default true e is the centre of ste_fit's default prior of e (its
// mean), and moves with a prior given: the midpoint of a flat one.
TEST(SimulatorTest, DefaultTrueEIsInsideTheFitsPrior) {
  const model::ModelOptions prior;
  ASSERT_FALSE(prior.e_prior_flat());
  EXPECT_EQ(OswaldInsideFitPrior(), prior.e_prior_mean);
  EXPECT_GT(OswaldInsideFitPrior(), prior.e_min);
  EXPECT_LT(OswaldInsideFitPrior(), prior.e_max);
  model::ModelOptions flat;
  flat.e_prior_sd = 0.0;
  flat.e_min = 0.6;
  flat.e_max = 0.7;
  EXPECT_DOUBLE_EQ(OswaldInsideFitPrior(flat), 0.65);
  model::ModelOptions paper;
  paper.UsePaperEPrior();
  EXPECT_DOUBLE_EQ(OswaldInsideFitPrior(paper), 0.92);
}

TEST(SimulatorTest, ObservationQuantisationAndTiming) {
  FleetOptions fo;
  fo.typecode = "B744";
  fo.seed = 3;
  fo.n_flights = 5;
  fo.base = BaseOptions();
  fo.base.obs.gap_probability = 0.05;
  fo.base.obs.tas = true;
  fo.base.obs.temperature = true;
  const auto flights = SimulateFleet(fo);
  int n_int = 0, n_gap = 0;
  double sum = 0, lo = 1e9, hi = -1e9;
  for (const auto& f : flights) {
    const auto& r = f.observed;
    ASSERT_GT(r.size(), 100u);
    ASSERT_EQ(r.tas_mps.size(), r.size());
    ASSERT_EQ(r.temperature_K.size(), r.size());
    EXPECT_EQ(r.typecode, "B744");
    EXPECT_EQ(r.icao24.size(), 6u);
    EXPECT_FALSE(r.callsign.empty());
    for (size_t i = 0; i < r.size(); ++i) {
      const double alt_ft = r.altitude_m[i] / kFoot_m;
      EXPECT_NEAR(alt_ft / 25.0, std::round(alt_ft / 25.0), 1e-9) << alt_ft;
      const double gs = r.groundspeed_mps[i] / kKnot_mps;
      EXPECT_NEAR(gs, std::round(gs), 1e-9);
      const double vr = r.vertical_rate_mps[i] / kFootPerMinute_mps;
      EXPECT_NEAR(vr / 64.0, std::round(vr / 64.0), 1e-9) << vr;
      const double trk = r.track_rad[i] / kDeg_rad;
      EXPECT_NEAR(trk, std::round(trk), 1e-9);
      EXPECT_GE(trk, 0.0);
      EXPECT_LT(trk, 360.0);
      const double tas = r.tas_mps[i] / kKnot_mps;
      EXPECT_NEAR(tas, std::round(tas), 1e-9);
      const double tc = (r.temperature_K[i] - 273.15) / 0.25;
      EXPECT_NEAR(tc, std::round(tc), 1e-6);
      EXPECT_EQ(r.line[i], static_cast<int>(i) + 2);
      if (i == 0) continue;
      const double d = r.time_s[i] - r.time_s[i - 1];
      if (d > 1.2 + 1e-6) {
        ++n_gap;
        EXPECT_GE(d, 0.8 + 3.0 - 1e-6);
        EXPECT_LE(d, 1.2 + 8.0 + 1e-6);
      } else {
        ++n_int;
        sum += d;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
    }
  }
  const double mean = sum / n_int;
  const double rate = static_cast<double>(n_gap) / (n_int + n_gap);
  std::printf("updates: %d regular intervals, mean %.4f s, range [%.3f, %.3f] s; %d gaps, rate %.4f (configured 0.05)\n",
              n_int, mean, lo, hi, n_gap, rate);
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_GE(lo, 0.8 - 1e-6);
  EXPECT_LE(hi, 1.2 + 1e-6);
  EXPECT_LT(lo, 0.83);  // the jitter range is used
  EXPECT_GT(hi, 1.17);
  const double n_all = n_int + n_gap;
  EXPECT_NEAR(rate, 0.05, 4 * std::sqrt(0.05 * 0.95 / n_all));
  // Default: no optional columns.
  const SimulatedFlight d = SimulateClimb(B744(), BaseOptions());
  EXPECT_TRUE(d.observed.tas_mps.empty());
  EXPECT_TRUE(d.observed.temperature_K.empty());
}

TEST(SimulatorTest, NoiseFreeUnquantisedObservationsMatchTruth) {
  const SimulatedFlight f = SimulateClimb(B744(), CleanObs(BaseOptions()));
  const auto& r = f.observed;
  const auto& t = f.truth;
  // Epoch times carry 2.4e-7 s resolution, i.e. ~3e-6 m of altitude at 12 m/s.
  for (size_t i = 0; i < r.size(); i += 17) {
    EXPECT_NEAR(r.altitude_m[i], Interp(t.time_s, t.altitude_m, r.time_s[i]), 1e-4);
    EXPECT_NEAR(r.vertical_rate_mps[i], Interp(t.time_s, t.hdot_mps, r.time_s[i]), 1e-4);
    EXPECT_NEAR(r.groundspeed_mps[i], Interp(t.time_s, t.groundspeed_mps, r.time_s[i]), 1e-4);
  }
}

// ----- Effects --------------------------------------------------------------------------------

TEST(EffectsTest, ParseEffectVocabularyAndErrors) {
  Effects e;
  std::string why;
  EXPECT_TRUE(ParseEffect("wind=25", &e, &why));
  EXPECT_DOUBLE_EQ(e.wind_ref_mps, 25 * kKnot_mps);
  EXPECT_TRUE(ParseEffect("bank=25,duration=30", &e, &why)) << why;
  EXPECT_DOUBLE_EQ(e.bank_rad, 25 * kDeg_rad);
  EXPECT_DOUBLE_EQ(e.bank_duration_s, 30);
  EXPECT_TRUE(ParseEffect("lag=2,stream=vertical_rate", &e, &why)) << why;
  EXPECT_EQ(e.lag_stream, LagStream::kVerticalRate);
  EXPECT_TRUE(ParseEffect("config=0.02,alt_ft=5000", &e, &why)) << why;
  EXPECT_DOUBLE_EQ(e.config_retract_alt_m, 5000 * kFoot_m);
  EXPECT_EQ(e.ActiveNames(), (std::vector<std::string>{"wind", "bank", "config", "lag"}));
  EXPECT_FALSE(ParseEffect("gust=3", &e, &why));
  EXPECT_NE(why.find("wind, temperature, derate, thrust, bank, config, fuelburn, lag"), std::string::npos) << why;
  EXPECT_FALSE(ParseEffect("wind", &e, &why));
  EXPECT_FALSE(ParseEffect("wind=abc", &e, &why));
  EXPECT_FALSE(ParseEffect("derate=1.5", &e, &why));
  EXPECT_NE(why.find("derate"), std::string::npos);
  EXPECT_FALSE(ParseEffect("bank=20,speed=3", &e, &why));
  EXPECT_NE(why.find("duration"), std::string::npos) << why;
  EXPECT_FALSE(ParseEffect("lag=2,stream=foo", &e, &why));
}

TEST(EffectsTest, WindChangesGroundspeedNotTheAirspeedSchedule) {
  SimOptions o = CleanObs(BaseOptions());
  const SimulatedFlight calm = SimulateClimb(B744(), o);
  o.effects = Parse({"wind=40"});
  const SimulatedFlight windy = SimulateClimb(B744(), o);
  const auto& t = windy.truth;
  const double w_ref = 40 * kKnot_mps, h_ref = 10000 * kFoot_m;
  double max_err = 0, max_tas_diff = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const double w = w_ref * t.altitude_m[i] / h_ref;
    // Groundspeed = TAS cos(gamma) + w(h): the wind blows along the (unchanged) course.
    max_err = std::max(max_err, std::fabs(t.groundspeed_mps[i] - (t.tas_mps[i] * std::cos(t.gamma_rad[i]) + w)));
    EXPECT_NEAR(t.wind_along_mps[i], w, 1e-9);
    if (IsHold(windy, i) && t.altitude_m[i] < 9900 * kFoot_m && t.altitude_m[i] > 6000 * kFoot_m) {
      // Same CAS schedule: same TAS at the same altitude.
      const double tas_calm = Interp(calm.truth.altitude_m, calm.truth.tas_mps, t.altitude_m[i]);
      max_tas_diff = std::max(max_tas_diff, std::fabs(t.tas_mps[i] - tas_calm));
    }
  }
  EXPECT_LT(max_err, 1e-9);
  EXPECT_LT(max_tas_diff, 1e-6);
  // Observed groundspeed: truth groundspeed at the same time.
  const auto& r = windy.observed;
  for (size_t i = 0; i < r.size(); i += 13)
    EXPECT_NEAR(r.groundspeed_mps[i], Interp(t.time_s, t.groundspeed_mps, r.time_s[i]), 1e-4);
  // An increasing tailwind takes energy: at 8000 ft (CAS hold) the climb rate follows from
  // m V (V' + cos(gamma) W') hdot + m g hdot = (T - D) V, with V' and W' = w_ref / h_ref by hand.
  const double h8 = 8000 * kFoot_m;
  const double hd_calm = Interp(calm.truth.altitude_m, calm.truth.hdot_mps, h8);
  const double hd_wind = Interp(t.altitude_m, t.hdot_mps, h8);
  const double v = Interp(t.altitude_m, t.tas_mps, h8);
  const double dvdh = (Interp(t.altitude_m, t.tas_mps, h8 + 30) - Interp(t.altitude_m, t.tas_mps, h8 - 30)) / 60;
  const double cg = std::cos(Interp(t.altitude_m, t.gamma_rad, h8));
  const double excess = Interp(t.altitude_m, t.thrust_N, h8) - Interp(t.altitude_m, t.drag_N, h8);
  const double hd_hand = excess * v / (o.mass_kg * (v * dvdh + v * cg * w_ref / h_ref + kG0_mps2));
  std::printf("wind 40 kt: climb rate at 8000 ft %.1f ft/min (hand %.1f), calm %.1f ft/min\n",
              hd_wind / kFootPerMinute_mps, hd_hand / kFootPerMinute_mps, hd_calm / kFootPerMinute_mps);
  EXPECT_NEAR(hd_wind / hd_hand, 1.0, 1e-4);
  EXPECT_LT(hd_wind, 0.95 * hd_calm);
  // With the inertial term off, the vertical profile equals the calm one.
  o.effects = Parse({"wind=40,inertia=0"});
  const SimulatedFlight noin = SimulateClimb(B744(), o);
  ASSERT_EQ(noin.truth.size(), calm.truth.size());
  for (size_t i = 0; i < calm.truth.size(); ++i) EXPECT_EQ(noin.truth.altitude_m[i], calm.truth.altitude_m[i]);
}

TEST(EffectsTest, TemperatureChangesDensityByTheIsaRatio) {
  SimOptions o = CleanObs(BaseOptions());
  o.effects = Parse({"temperature=15"});
  o.obs.temperature = true;
  const SimulatedFlight f = SimulateClimb(B744(), o);
  const auto& t = f.truth;
  for (size_t i = 0; i < t.size(); i += 50) {
    const double h = t.altitude_m[i];
    // Hand ISA: p = p0 (1 - 0.0065 h / 288.15)^5.25588, T_isa = 288.15 - 0.0065 h.
    const double t_isa = 288.15 - 0.0065 * h;
    const double p = 101325.0 * std::pow(t_isa / 288.15, 5.25588);
    const double rho_isa = p / (287.05287 * t_isa);
    EXPECT_NEAR(t.temperature_K[i], t_isa + 15, 1e-9);
    EXPECT_NEAR(t.density_kgpm3[i] / rho_isa, t_isa / (t_isa + 15), 2e-5);
    // Geometric climb rate = pressure-altitude rate x T / T_isa.
    EXPECT_NEAR(t.vs_mps[i] / t.hdot_mps[i], (t_isa + 15) / t_isa, 1e-12);
    // Mach from the true temperature.
    EXPECT_NEAR(t.mach[i], t.tas_mps[i] / std::sqrt(1.4 * 287.05287 * (t_isa + 15)), 1e-12);
  }
  // The temperature column reports the true temperature.
  EXPECT_NEAR(f.observed.temperature_K[0], t.temperature_K[0], 1e-9);
  EXPECT_DOUBLE_EQ(f.effects.total_dT_K, 15.0);
}

TEST(EffectsTest, DerateLowersThrustByTheFactorAndTheClimbRate) {
  SimOptions o = CleanObs(BaseOptions());
  const SimulatedFlight full = SimulateClimb(B744(), o);
  o.effects = Parse({"derate=0.1"});
  const SimulatedFlight der = SimulateClimb(B744(), o);
  for (size_t i = 0; i < der.truth.size(); ++i)
    EXPECT_NEAR(der.truth.thrust_N[i] / der.truth.thrust_max_N[i], 0.9, 1e-14);
  // At the same altitude in a CAS hold (same V, V', so the climb rate scales with the excess
  // thrust): hdot ratio = (0.9 Tmax(VS_derated) - D) / (T - D), Tmax from the library.
  const auto thrust = B744().MakeThrust(physics::ThrustForm::kExact);
  for (double h_ft : {6000.0, 8000.0}) {
    const double h = h_ft * kFoot_m;
    const auto& a = full.truth;
    const auto& b = der.truth;
    const double t_full = Interp(a.altitude_m, a.thrust_N, h), d_full = Interp(a.altitude_m, a.drag_N, h);
    const double v = Interp(b.altitude_m, b.tas_mps, h), vs = Interp(b.altitude_m, b.vs_mps, h);
    const double t_der = 0.9 * thrust.Climb(v, h, vs, 0.0);
    const double ratio = Interp(b.altitude_m, b.hdot_mps, h) / Interp(a.altitude_m, a.hdot_mps, h);
    const double hand = (t_der - Interp(b.altitude_m, b.drag_N, h)) / (t_full - d_full);
    std::printf("derate 0.1 at %.0f ft: thrust ratio %.4f, climb-rate ratio %.4f, hand %.4f\n", h_ft, t_der / t_full,
                ratio, hand);
    EXPECT_NEAR(ratio, hand, 1e-4);
    EXPECT_NEAR(Interp(b.altitude_m, b.thrust_N, h) / t_der, 1.0, 1e-6);
    EXPECT_LT(ratio, 0.9);
  }
  EXPECT_GT(der.truth.time_s.back() - der.truth.time_s.front(), full.truth.time_s.back() - full.truth.time_s.front());
}

TEST(EffectsTest, BankGivesLoadFactorAndTurnRate) {
  SimOptions o = CleanObs(BaseOptions());
  o.effects = Parse({"bank=25,duration=60"});
  const SimulatedFlight f = SimulateClimb(B744(), o);
  const auto& t = f.truth;
  const double phi = 25 * kDeg_rad;
  ASSERT_TRUE(std::isfinite(f.effects.bank_start_s));
  EXPECT_NEAR(f.effects.bank_end_s - f.effects.bank_start_s, 60 + 2 * 25.0 / 5.0, 1e-9);
  int n_turn = 0;
  double max_rate_err = 0;
  for (size_t i = 1; i + 1 < t.size(); ++i) {
    const bool full_bank = t.bank_rad[i - 1] == phi && t.bank_rad[i] == phi && t.bank_rad[i + 1] == phi;
    if (t.time_s[i] < f.effects.bank_start_s || t.time_s[i] > f.effects.bank_end_s) {
      EXPECT_EQ(t.load_factor[i], 1.0);
    }
    if (!full_bank) continue;
    ++n_turn;
    EXPECT_NEAR(t.load_factor[i], 1.0 / std::cos(phi), 1e-14);
    double dpsi = std::remainder(t.track_rad[i + 1] - t.track_rad[i - 1], 2 * units::kPi);
    const double rate = dpsi / (2 * o.integration_dt_s);
    const double expected = kG0_mps2 * std::tan(phi) / t.tas_mps[i];
    max_rate_err = std::max(max_rate_err, std::fabs(rate / expected - 1));
    // C_L raised by the load factor.
    const double qs = physics::DynamicPressureArea(t.density_kgpm3[i], t.tas_mps[i], B744().wing_area_m2);
    EXPECT_NEAR(t.cl[i], physics::LiftCoefficient(t.mass_kg[i], t.gamma_rad[i], qs) / std::cos(phi), 1e-12);
  }
  std::printf("bank 25 deg: %d full-bank steps, max |track rate / (g tan(phi) / V) - 1| = %.3g\n", n_turn, max_rate_err);
  EXPECT_GT(n_turn, 550);
  EXPECT_LT(max_rate_err, 1e-4);
  // Observed track turns: about g tan(phi)/V * 60 s (~ 2 deg/s) over the plateau.
  double turned = 0;
  for (size_t i = 1; i < t.size(); ++i) turned += std::remainder(t.track_rad[i] - t.track_rad[i - 1], 2 * units::kPi);
  EXPECT_GT(turned / kDeg_rad, 100.0);
}

TEST(EffectsTest, ConfigAddsDragOnlyBelowRetractionAltitude) {
  SimOptions o = CleanObs(BaseOptions());
  o.effects = Parse({"config=0.02,alt_ft=4000"});
  const SimulatedFlight f = SimulateClimb(B744(), o);
  const auto& t = f.truth;
  const double h_r = 4000 * kFoot_m;
  int below = 0, above = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t.altitude_m[i] < h_r) {
      ++below;
      EXPECT_DOUBLE_EQ(t.cd0[i], 0.041);
    } else {
      ++above;
      EXPECT_DOUBLE_EQ(t.cd0[i], 0.021);
    }
    EXPECT_NEAR(t.cd[i], t.cd0[i] + t.k[i] * t.cl[i] * t.cl[i], 1e-15);
  }
  EXPECT_GT(below, 100);
  EXPECT_GT(above, 100);
  EXPECT_TRUE(std::isfinite(f.effects.config_retract_time_s));
}

TEST(EffectsTest, FuelburnDecreasesMassAtTheFuelFlowRate) {
  SimOptions o = CleanObs(BaseOptions());
  const SimulatedFlight still = SimulateClimb(B744(), o);
  for (double m : still.truth.mass_kg) EXPECT_EQ(m, 300000.0);
  o.effects = Parse({"fuelburn=1"});
  const SimulatedFlight f = SimulateClimb(B744(), o);
  const auto& t = f.truth;
  const auto& eng = B744().engine;
  double max_err = 0;
  for (size_t i = 1; i + 1 < t.size(); ++i) {
    if (!Interior(f, i)) continue;  // thrust jumps with VS where the schedule switches
    const double rate = -(t.mass_kg[i + 1] - t.mass_kg[i - 1]) / (2 * o.integration_dt_s);
    // All engines: n ff_co (T / n) / (0.85 F00).
    const double expected = eng.fuel_flow_climb_kg_s * t.thrust_N[i] / (0.85 * eng.max_thrust_N);
    max_err = std::max(max_err, std::fabs(rate / expected - 1));
  }
  std::printf("fuelburn: %.1f kg burnt in %.0f s; max |dm/dt / fuel flow - 1| = %.3g\n", f.effects.fuel_burnt_kg,
              t.time_s.back() - t.time_s.front(), max_err);
  EXPECT_LT(max_err, 1e-5);
  EXPECT_GT(f.effects.fuel_burnt_kg, 500.0);
  EXPECT_LT(f.effects.fuel_burnt_kg, 5000.0);
  EXPECT_LT(f.mass_at_obs_kg.back(), f.mass_at_obs_kg.front());
}

// Shift s (in steps of 0.05 s) minimising the squared difference obs(t) - truth(t - s).
double BestLag(const trajectory::RawTrajectory& r, const std::vector<double>& obs, const TruthSeries& t,
               const std::vector<double>& truth_col, double scale) {
  double best = -1, best_err = 1e300;
  for (int k = 0; k <= 100; ++k) {
    const double s = 0.05 * k;
    double err = 0;
    int n = 0;
    for (size_t i = 0; i < r.size(); ++i) {
      if (std::isnan(obs[i]) || r.time_s[i] - 5.0 < t.time_s.front()) continue;
      const double d = (obs[i] - Interp(t.time_s, truth_col, r.time_s[i] - s)) / scale;
      err += d * d;
      ++n;
    }
    err /= n;
    if (err < best_err) { best_err = err; best = s; }
  }
  return best;
}

TEST(EffectsTest, LagShiftsTheChosenStream) {
  SimOptions o = CleanObs(BaseOptions());
  o.effects = Parse({"lag=2"});
  const SimulatedFlight f = SimulateClimb(B744(), o);
  const auto& r = f.observed;
  const auto& t = f.truth;
  const double lag_vr = BestLag(r, r.vertical_rate_mps, t, t.hdot_mps, 1.0);
  const double lag_gs = BestLag(r, r.groundspeed_mps, t, t.groundspeed_mps, 1.0);
  const double lag_alt = BestLag(r, r.altitude_m, t, t.altitude_m, 1.0);
  std::printf("lag=2: best shift vertical_rate %.2f s, groundspeed %.2f s, altitude %.2f s\n", lag_vr, lag_gs, lag_alt);
  EXPECT_NEAR(lag_vr, 2.0, 0.051);
  EXPECT_NEAR(lag_gs, 2.0, 0.051);
  EXPECT_NEAR(lag_alt, 0.0, 0.051);
  // The first 2 s have no velocity report yet.
  EXPECT_TRUE(std::isnan(r.vertical_rate_mps[0]));
  EXPECT_FALSE(std::isnan(r.altitude_m[0]));
  // Altitude stream alone.
  o.effects = Parse({"lag=3,stream=altitude"});
  const SimulatedFlight g = SimulateClimb(B744(), o);
  EXPECT_NEAR(BestLag(g.observed, g.observed.altitude_m, g.truth, g.truth.altitude_m, 1.0), 3.0, 0.051);
  EXPECT_NEAR(BestLag(g.observed, g.observed.vertical_rate_mps, g.truth, g.truth.hdot_mps, 1.0), 0.0, 0.051);
}

TEST(SimulatorTest, EffectsLeaveObservationDrawsUnchanged) {
  // Observation times come from their own random stream.
  SimOptions o = BaseOptions();
  const SimulatedFlight a = SimulateClimb(B744(), o);
  o.effects = Parse({"wind=20"});
  const SimulatedFlight b = SimulateClimb(B744(), o);
  const size_t n = std::min(a.observed.size(), b.observed.size());
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(a.observed.time_s[i], b.observed.time_s[i]);
}

TEST(SimulatorTest, ValidationAndFailures) {
  std::string why;
  SimOptions o = BaseOptions();
  EXPECT_TRUE(o.Validate(&why)) << why;
  o.mass_kg = 0;
  EXPECT_FALSE(o.Validate(&why));
  EXPECT_NE(why.find("mass_kg"), std::string::npos);
  EXPECT_THROW(SimulateClimb(B744(), o), std::invalid_argument);
  o = BaseOptions();
  o.typecode = "A320";
  EXPECT_THROW(SimulateClimb(B744(), o), std::invalid_argument);
  // Far too heavy with a heavy derate: cannot climb, named in the message.
  o = BaseOptions();
  o.mass_kg = 900000;
  o.effects.derate = 0.5;
  try {
    SimulateClimb(B744(), o);
    ADD_FAILURE() << "expected a runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot climb"), std::string::npos) << e.what();
  }
  SpeedSchedule s = SpeedSchedule::Default();
  EXPECT_TRUE(s.Validate(&why)) << why;
  s.segments[2].cas_mps += 1;  // hold does not hold the CAS reached
  EXPECT_FALSE(s.Validate(&why));
  FleetOptions fo;
  fo.typecode = "XXXX";
  EXPECT_THROW(SimulateFleet(fo), aircraft::UnknownAircraftError);
}

}  // namespace
}  // namespace ste::sim

namespace ste::sim {
namespace {

TEST(SpeedScheduleTest, CappedAtVmo) {
  const SpeedSchedule s = SpeedSchedule::Default().Capped(260 * kKnot_mps);
  std::string why;
  ASSERT_TRUE(s.Validate(&why)) << why << " / " << s.Describe();
  ASSERT_EQ(s.segments.size(), 5u) << s.Describe();
  EXPECT_DOUBLE_EQ(s.segments[1].cas_mps, 250 * kKnot_mps);
  EXPECT_DOUBLE_EQ(s.segments[3].cas_mps, 260 * kKnot_mps);
  EXPECT_EQ(s.segments[4].kind, SpeedSegmentKind::kHoldCas);
  const SpeedSchedule c = SpeedSchedule::Default().Capped(240 * kKnot_mps);
  ASSERT_TRUE(c.Validate(&why)) << why;
  EXPECT_EQ(c.segments.size(), 3u) << c.Describe();
  EXPECT_DOUBLE_EQ(c.segments.back().cas_mps, 240 * kKnot_mps);
  // Fleet schedules stay 10 kt below VMO (a B744 with a fictitious 270 kt VMO).
  aircraft::AircraftSpec slow = B744();
  slow.vmo_kt = 270;
  FleetOptions fo;
  fo.typecode = "B744";
  fo.n_flights = 2;
  const auto flights = SimulateFleet(slow, fo);
  const double vmo = 270 * kKnot_mps;
  for (const auto& f : flights)
    for (double cas : f.truth.cas_mps) EXPECT_LE(cas, vmo - 10 * kKnot_mps + 1e-9);
}

}  // namespace
}  // namespace ste::sim
