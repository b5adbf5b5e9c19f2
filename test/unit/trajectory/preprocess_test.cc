// Preprocessing on analytic climbs (known derivatives), segmentation, gaps, spikes,
// and the bundled example files.
#include "ste/trajectory/preprocess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "ste/io/trajectory_csv.h"
#include "ste/physics/atmosphere.h"
#include "ste/trajectory/smoothing.h"
#include "ste/units.h"
#include "test_util.h"

namespace ste::trajectory {
namespace {

using units::kFoot_m;
using units::kKnot_mps;
constexpr double kT0 = 1.6e9;

// Analytic climb: h(t) = 600 + 10 t + 0.02 t^2 m, V(t) = 130 + 0.3 t m/s.
double H(double t) { return 600.0 + 10.0 * t + 0.02 * t * t; }
double Vs(double t) { return 10.0 + 0.04 * t; }
double V(double t) { return 130.0 + 0.3 * t; }

struct Synth {
  double dt_s = 1.0;
  double t_end_s = 240.0;
  double jitter_s = 0.0;      // uniform +-jitter on sample times
  bool quantise = false;      // altitude to 25 ft, speed to 1 kt
  bool tas_column = true;     // V as TAS (else as groundspeed)
  unsigned seed = 1;
};

RawTrajectory MakeRaw(const Synth& s) {
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> jit(-s.jitter_s, s.jitter_s);
  RawTrajectory raw;
  raw.file = "synthetic.csv";
  int line = 2;
  for (double tn = 0.0; tn <= s.t_end_s + 1e-9; tn += s.dt_s) {
    const double t = tn + (s.jitter_s > 0 ? jit(rng) : 0.0);
    double h = H(t), v = V(t);
    if (s.quantise) {
      h = 25.0 * kFoot_m * std::round(h / (25.0 * kFoot_m));
      v = kKnot_mps * std::round(v / kKnot_mps);
    }
    raw.time_s.push_back(kT0 + t);
    raw.line.push_back(line++);
    raw.altitude_m.push_back(h);
    raw.vertical_rate_mps.push_back(Vs(t));
    raw.track_rad.push_back(0.0);
    if (s.tas_column) raw.tas_mps.push_back(v);
    raw.groundspeed_mps.push_back(v);
  }
  return raw;
}

double Rms(const std::vector<double>& e) {
  double s = 0;
  for (double x : e) s += x * x;
  return std::sqrt(s / e.size());
}

void ExpectDataError(const std::function<void()>& f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no DataError; expected '" << text << "'";
  } catch (const io::DataError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    EXPECT_EQ(e.kind(), io::ErrorKind::kData);
  }
}

TEST(Preprocess, NoiselessQuadraticReproduced) {
  const FlightSeries s = Preprocess(MakeRaw(Synth{}));
  ASSERT_GT(s.size(), 100u);
  EXPECT_EQ(s.airspeed_source, AirspeedSource::kTas);
  EXPECT_DOUBLE_EQ(s.dt_s, 1.0);
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = s.t0_epoch_s - kT0 + s.time_s[i];
    ASSERT_NEAR(s.altitude_m[i], H(t), 1e-9 * H(t));
    ASSERT_NEAR(s.vs_mps[i], Vs(t), 1e-9);
    ASSERT_NEAR(s.tas_mps[i], V(t), 1e-9);
    ASSERT_NEAR(s.accel_mps2[i], 0.3, 1e-9);
    ASSERT_NEAR(s.gamma_rad[i], std::asin(Vs(t) / V(t)), 1e-9);
    ASSERT_NEAR(s.track_rate_radps[i], 0.0, 1e-12);
    ASSERT_NEAR(s.altitude_obs_m[i], H(t), 1e-9 * H(t));
    ASSERT_NEAR(s.tas_obs_mps[i], V(t), 1e-9);
  }
  EXPECT_TRUE(s.temperature_obs_K.empty());
  EXPECT_TRUE(s.mass_obs_kg.empty());
  EXPECT_EQ(s.vs_obs_mps.size(), s.size());
}

// A file with CAS and no TAS: the TAS is the CAS converted through the ISA at
// each row's pressure altitude, with the file's temperature where it has one.
// The CAS is made from the known TAS V(t); a conversion that ignored the
// temperature (+15 K here) would be off by about 2.6 %.
TEST(Preprocess, CasColumnGivesTheTrueAirspeed) {
  for (const double dT : {0.0, 15.0}) {
    SCOPED_TRACE(dT);
    Synth syn;
    syn.tas_column = false;
    RawTrajectory raw = MakeRaw(syn);
    for (size_t i = 0; i < raw.size(); ++i) {
      const double h = raw.altitude_m[i], tas = V(raw.time_s[i] - kT0);
      raw.cas_mps.push_back(physics::TasToCas<physics::IsaAtmosphere>(tas, h, dT));
      if (dT != 0.0) raw.temperature_K.push_back(physics::IsaAtmosphere::Temperature(h, dT));
      raw.groundspeed_mps[i] = tas - 20.0;  // a headwind the airspeed must not see
    }
    const FlightSeries s = Preprocess(raw);
    EXPECT_EQ(s.airspeed_source, AirspeedSource::kCas);
    EXPECT_TRUE(IsAirRelative(s.airspeed_source));
    ASSERT_GT(s.size(), 100u);
    for (size_t i = 0; i < s.size(); ++i) {
      const double t = s.t0_epoch_s - kT0 + s.time_s[i];
      ASSERT_NEAR(s.tas_obs_mps[i], V(t), 1e-6 * V(t)) << i;
      ASSERT_NEAR(s.tas_mps[i], V(t), 1e-6 * V(t)) << i;
    }
    bool stated = false;
    for (const auto& a : s.assumptions) stated |= a.find("TAS from the CAS column") != std::string::npos;
    EXPECT_TRUE(stated);
  }
}

// TAS with a groundspeed that differs by a wind growing in time, W(t) = 5 +
// 0.04 t m/s (a tailwind gradient met in the climb): the wind's rate 0.04
// m/s^2 is reported per step (the energy balance needs it besides dTAS/dt),
// and not when the option is off or there is no groundspeed.
TEST(Preprocess, WindShearFromGroundspeedMinusTas) {
  RawTrajectory raw = MakeRaw(Synth{});
  for (size_t i = 0; i < raw.size(); ++i) raw.groundspeed_mps[i] = raw.tas_mps[i] + 5.0 + 0.04 * (raw.time_s[i] - kT0);
  const FlightSeries s = Preprocess(raw);
  ASSERT_EQ(s.wind_accel_mps2.size(), s.size());
  for (size_t i = 0; i < s.size(); ++i) ASSERT_NEAR(s.wind_accel_mps2[i], 0.04, 1e-9) << i;
  for (size_t i = 0; i < s.size(); ++i) ASSERT_NEAR(s.accel_mps2[i], 0.3, 1e-9) << i;  // dTAS/dt unchanged
  bool stated = false;
  for (const auto& a : s.assumptions) stated |= a.find("wind shear: the along-track wind") != std::string::npos;
  EXPECT_TRUE(stated);
  PreprocessOptions off;
  off.wind_shear_from_groundspeed = false;
  EXPECT_TRUE(Preprocess(raw, off).wind_accel_mps2.empty());
  RawTrajectory no_gs = raw;
  no_gs.groundspeed_mps.clear();
  EXPECT_TRUE(Preprocess(no_gs).wind_accel_mps2.empty());
  Synth gs_only;
  gs_only.tas_column = false;  // the groundspeed is the speed: no wind to know
  EXPECT_TRUE(Preprocess(MakeRaw(gs_only)).wind_accel_mps2.empty());
}

// A roll column: the load factor 1 / cos(roll) on the grid (a roll that grows linearly
// to 30 deg and back, so the interpolated value is known), wings level at a missing cell,
// a row beyond 60 deg dropped and counted, and the choice stated.
TEST(Preprocess, RollColumnGivesTheLoadFactor) {
  RawTrajectory raw = MakeRaw(Synth{});
  const double deg = M_PI / 180;
  auto roll_at = [&](double t) { return (t < 120 ? t : 240 - t) * 0.25 * deg; };  // 0 .. 30 deg .. 0
  for (size_t i = 0; i < raw.size(); ++i) raw.roll_rad.push_back(roll_at(raw.time_s[i] - kT0));
  raw.roll_rad[100] = 75 * deg;  // a wrong reading
  raw.roll_rad[60] = trajectory::kMissing;
  const FlightSeries s = Preprocess(raw);
  ASSERT_EQ(s.load_factor.size(), s.size());
  bool saw_missing = false;
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = s.t0_epoch_s - kT0 + s.time_s[i];
    if (std::fabs(t - 60) < 1e-6) {  // the missing cell: wings level
      EXPECT_EQ(s.load_factor[i], 1.0);
      saw_missing = true;
    }
    if (std::fabs(t - 60) <= 1.5 || std::fabs(t - 120) <= 1.5) continue;  // next to the gap, or across the peak
    ASSERT_NEAR(s.load_factor[i], 1.0 / std::cos(roll_at(t)), 1e-9) << t;  // row 100's neighbours bridge it linearly
  }
  EXPECT_TRUE(saw_missing);
  EXPECT_EQ(s.dropped.CountOf("roll beyond +-60 deg"), 1);
  bool stated = false;
  for (const auto& a : s.assumptions) stated |= a.find("roll: the lift carries the load factor") != std::string::npos;
  EXPECT_TRUE(stated);
  EXPECT_TRUE(Preprocess(MakeRaw(Synth{})).load_factor.empty());
}

TEST(Preprocess, GroundspeedPathSpeedAndChainRule) {
  Synth syn;
  syn.tas_column = false;
  const FlightSeries s = Preprocess(MakeRaw(syn));
  EXPECT_EQ(s.airspeed_source, AirspeedSource::kGroundspeed);
  bool stated = false;
  for (const auto& a : s.assumptions) stated |= a == "no wind: airspeed taken as sqrt(groundspeed^2 + vertical_speed^2)";
  EXPECT_TRUE(stated);
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = s.t0_epoch_s - kT0 + s.time_s[i];
    const double path = std::hypot(V(t), Vs(t));
    ASSERT_NEAR(s.tas_mps[i], path, 1e-9);
    ASSERT_NEAR(s.accel_mps2[i], (V(t) * 0.3 + Vs(t) * 0.04) / path, 1e-9);
  }
}

TEST(Preprocess, SegmentationPicksTheCrossingRows) {
  const FlightSeries s = Preprocess(MakeRaw(Synth{}));
  // h(t) = 914.4 m (3000 ft) at t = (-10 + sqrt(100 + 0.08 * 314.4)) / 0.04 = 29.68 s;
  // h(t) = 3048 m (10000 ft) at t = (-10 + sqrt(100 + 0.08 * 2448)) / 0.04 = 180 s.
  const double ta = (-10 + std::sqrt(100 + 0.08 * (914.4 - 600))) / 0.04;
  const double tb = (-10 + std::sqrt(100 + 0.08 * (3048 - 600))) / 0.04;
  EXPECT_DOUBLE_EQ(s.t0_epoch_s, kT0 + std::floor(ta));
  EXPECT_DOUBLE_EQ(s.t0_epoch_s + s.time_s.back(), kT0 + std::ceil(tb));
  EXPECT_LE(s.altitude_obs_m.front(), 914.4);
  EXPECT_GE(s.altitude_obs_m.back(), 3048.0);
  EXPECT_NE(s.assumptions[0].find("climb window 3000-10000 ft"), std::string::npos) << s.assumptions[0];

  PreprocessOptions o;
  o.climb_floor_ft = 5000;
  o.climb_ceiling_ft = 8000;
  const FlightSeries w = Preprocess(MakeRaw(Synth{}), o);
  EXPECT_GT(w.t0_epoch_s, s.t0_epoch_s);
  EXPECT_LT(w.size(), s.size());
}

// RMS error bound from white quantisation noise: q / sqrt(12) / sqrt(sum t_k^2) over the
// effective window, times 2 for irregular sampling and the finite sample.
double Bound(double q, double dt, double window) { return 2.0 * LocalDerivativeNoise(q / std::sqrt(12.0), dt, window); }

TEST(Preprocess, QuantisedOneSecondRecoversDerivatives) {
  Synth syn;
  syn.quantise = true;
  syn.jitter_s = 0.2;
  const FlightSeries s = Preprocess(MakeRaw(syn));
  std::vector<double> evs, eacc, eh;
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = s.t0_epoch_s - kT0 + s.time_s[i];
    evs.push_back(s.vs_mps[i] - Vs(t));
    eacc.push_back(s.accel_mps2[i] - 0.3);
    eh.push_back(s.altitude_m[i] - H(t));
  }
  // 25 ft = 7.62 m: bound 2 * 2.2 m / sqrt(770) = 0.16 m/s; 1 kt: 2 * 0.149 / sqrt(770) = 0.011 m/s^2.
  EXPECT_LT(Rms(evs), Bound(25 * kFoot_m, 1.0, 20.0));
  EXPECT_LT(Rms(eacc), Bound(kKnot_mps, 1.0, 20.0));
  EXPECT_LT(Rms(eh), 25 * kFoot_m / std::sqrt(12.0));  // smoothing beats the raw quantisation
  // Sanity: the error is not trivially zero (quantisation was applied).
  EXPECT_GT(Rms(evs), 0.01);
}

TEST(Preprocess, QuantisedTenSecondRecoversDerivatives) {
  Synth syn;
  syn.quantise = true;
  syn.dt_s = 10.0;
  syn.t_end_s = 300.0;
  const FlightSeries s = Preprocess(MakeRaw(syn));
  EXPECT_DOUBLE_EQ(s.dt_s, 10.0);
  ASSERT_GE(s.size(), 10u);
  std::vector<double> evs, eacc;
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = s.t0_epoch_s - kT0 + s.time_s[i];
    evs.push_back(s.vs_mps[i] - Vs(t));
    eacc.push_back(s.accel_mps2[i] - 0.3);
  }
  // Window widened to (2 + 2) * 10 s = 40 s: 5 samples, sum t^2 = 1000 s^2.
  EXPECT_LT(Rms(evs), Bound(25 * kFoot_m, 10.0, 40.0));
  EXPECT_LT(Rms(eacc), Bound(kKnot_mps, 10.0, 40.0));
}

TEST(Preprocess, NoClimb) {
  RawTrajectory descent = MakeRaw(Synth{});
  std::reverse(descent.altitude_m.begin(), descent.altitude_m.end());
  ExpectDataError([&] { Preprocess(descent); },
                  "synthetic.csv: no climb through 3000-10000 ft: altitude range 1969-13622 ft (the window is "
                  "crossed, but not climbing)");
  RawTrajectory ground = MakeRaw(Synth{});
  for (size_t i = 0; i < ground.size(); ++i) {
    ground.altitude_m[i] = (i % 5) * 20 * kFoot_m;
    ground.tas_mps[i] = 20 * kKnot_mps;
  }
  // Taxiing at 20 kt is outside the airspeed domain: nothing is left, and the message says why.
  ExpectDataError([&] { Preprocess(ground); },
                  "no usable climb segment: no row has time, altitude and speed in range; dropped: " +
                      std::to_string(ground.size()) + " speed out of range (50 kt, 700 kt)");
  for (size_t i = 0; i < ground.size(); ++i) ground.tas_mps[i] = 60 * kKnot_mps;  // a take-off roll
  ExpectDataError([&] { Preprocess(ground); }, "no climb through 3000-10000 ft: altitude range 0-80 ft");
}

TEST(Preprocess, LongGapCutsTheSegment) {
  RawTrajectory a = MakeRaw(Synth{});
  // Shift every row after t = 80 s by 10 h: the climb continues after the gap.
  for (size_t i = 0; i < a.size(); ++i)
    if (a.time_s[i] - kT0 > 80.5) a.time_s[i] += 36000.0;
  const FlightSeries s = Preprocess(a);
  // h = 3048 m exactly at t = 180 s (sqrt(295.84) = 17.2). Grid from t = 29 to 36180:
  // points 81..36080 (36000) lie inside the gap; the piece after it (36081..36180, 100
  // points) is longer than the one before (29..80, 52 points).
  EXPECT_EQ(s.dropped.CountOf("grid points in gaps > 30 s"), 36000);
  EXPECT_EQ(s.dropped.CountOf("grid points outside the longest gap-free piece"), 52);
  EXPECT_DOUBLE_EQ(s.t0_epoch_s, kT0 + 36081.0);
  EXPECT_EQ(s.size(), 100u);
  EXPECT_FALSE(s.warnings.empty());
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = s.t0_epoch_s - kT0 - 36000.0 + s.time_s[i];
    ASSERT_NEAR(s.vs_mps[i], Vs(t), 1e-9);
  }
}

TEST(Preprocess, SpikesRemovedAndCounted) {
  RawTrajectory a = MakeRaw(Synth{});
  a.altitude_m[100] += 20000 * kFoot_m;            // the E190 / A319 kind
  a.altitude_m[120] -= 700 * kFoot_m;
  a.vertical_rate_mps[60] = -17536 * 0.00508;      // the B789 kind: beyond any aircraft's
  a.vertical_rate_mps[70] = 9000 * 0.00508;        // within range, far off its neighbours
  a.tas_mps[140] += 80 * kKnot_mps;
  a.altitude_m[10] = std::nan("");
  a.tas_mps[11] = std::nan("");
  a.tas_mps[12] = 40 * kKnot_mps;                  // below 50 kt
  a.altitude_m[13] = 52000 * kFoot_m;              // above 51,000 ft
  const FlightSeries s = Preprocess(a);
  EXPECT_EQ(s.dropped.CountOf("altitude spike (> 500 ft off running median)"), 2);
  EXPECT_EQ(s.dropped.CountOf("vertical-rate spike (> 3000 ft/min off running median)"), 1);
  EXPECT_EQ(s.dropped.CountOf("TAS spike (> 30 kt off running median)"), 1);
  EXPECT_EQ(s.dropped.CountOf("missing altitude"), 1);
  EXPECT_EQ(s.dropped.CountOf("missing speed"), 1);
  EXPECT_EQ(s.dropped.CountOf("vertical rate out of range (+-15000 ft/min)"), 1);
  EXPECT_EQ(s.dropped.CountOf("speed out of range (50 kt, 700 kt)"), 1);
  EXPECT_EQ(s.dropped.CountOf("altitude out of range [-1500 ft, 51000 ft]"), 1);
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = s.t0_epoch_s - kT0 + s.time_s[i];
    ASSERT_NEAR(s.vs_mps[i], Vs(t), 1e-9);  // the remaining samples are exact
    ASSERT_NEAR(s.accel_mps2[i], 0.3, 1e-9);
  }
  PreprocessOptions off;
  off.outlier_threshold = 0;
  EXPECT_EQ(Preprocess(a, off).dropped.Count(DropCode::kOutlier), 0);
  // A scaled threshold is the one the reasons state: the 700 ft spike stays a spike no longer.
  PreprocessOptions lax;
  lax.outlier_threshold = 2;
  const FlightSeries l = Preprocess(a, lax);
  EXPECT_FALSE(l.dropped.Has("altitude spike (> 500 ft off running median)"));
  EXPECT_EQ(l.dropped.CountOf("altitude spike (> 1000 ft off running median)"), 1);
  EXPECT_EQ(l.dropped.CountOf("vertical-rate spike (> 6000 ft/min off running median)"), 1);
  EXPECT_EQ(l.dropped.CountOf("TAS spike (> 60 kt off running median)"), 1);
  // Whatever threshold the reasons state, the code is the same: the three spikes
  // and the 700 ft step, which the jump check (an implausible vertical speed)
  // still removes when the spike limit no longer does.
  EXPECT_EQ(l.dropped.CountOf("altitude jump (implausible vertical speed)"), 1);
  EXPECT_EQ(l.dropped.Count(DropCode::kOutlier), 4);
}

TEST(Preprocess, UnitWarnings) {
  // Metres labelled as feet: the altitude rate is 0.3048 of the vertical_rate column.
  RawTrajectory m;
  m.file = "m.csv";
  for (int i = 0; i <= 1200; ++i) {
    const double h_ft = 1000.0 + 2000.0 / 60.0 * i;  // 2000 ft/min
    m.time_s.push_back(kT0 + i);
    m.altitude_m.push_back(h_ft * kFoot_m * kFoot_m);  // metres value read as feet
    m.groundspeed_mps.push_back(250 * kKnot_mps);
    m.vertical_rate_mps.push_back(2000.0 * 0.00508);
  }
  const FlightSeries s = Preprocess(m);
  bool warned = false;
  for (const auto& w : s.warnings) warned |= w.find("metres labelled as feet") != std::string::npos;
  EXPECT_TRUE(warned);
  // Speeds in km/h read as kt: 480 "kt" below 10,000 ft.
  for (auto& v : m.groundspeed_mps) v = 480 * kKnot_mps;
  const FlightSeries k = Preprocess(m);
  warned = false;
  for (const auto& w : k.warnings) warned |= w.find("airspeeds look absurd") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(Preprocess, OptionsValidate) {
  std::string why;
  EXPECT_TRUE(PreprocessOptions{}.Validate(&why));
  PreprocessOptions o;
  o.climb_floor_ft = 12000;
  EXPECT_FALSE(o.Validate(&why));
  EXPECT_NE(why.find("climb_floor_ft"), std::string::npos);
  o = PreprocessOptions{};
  o.poly_order = 5;
  EXPECT_FALSE(o.Validate(&why));
  EXPECT_THROW(Preprocess(MakeRaw(Synth{}), o), std::invalid_argument);
  o = PreprocessOptions{};
  o.grid_step_s = 60;
  EXPECT_FALSE(o.Validate(&why));  // max_gap_s 30 < step
}

// Clean configuration: the analytic climb's C_L at a fixed mass falls as rho V^2 grows
// (0.57 at 3,000 ft to 0.43 at the top for 78 t on 122.6 m^2), so a limit between the two
// drops a leading run of grid points, as the flap retraction at a real climb's start does.
// The expected points come from C_L computed here with the ISA troposphere written out.
TEST(Preprocess, CleanConfigurationCheckDropsTheLeadingHighLiftPoints) {
  const RawTrajectory raw = MakeRaw(Synth{});
  PreprocessOptions off;
  off.lift_check_wing_area_m2 = 122.6;
  const FlightSeries all = Preprocess(raw, off);  // no mass: no check
  PreprocessOptions on = off;
  on.clean_check_max_mass_kg = 78000.0;
  on.max_clean_lift_coefficient = 0.5;
  const FlightSeries clean = Preprocess(raw, on);
  size_t expected = 0;
  for (size_t g = 0; g < all.size(); ++g) {
    const double T = 288.15 - 0.0065 * all.altitude_m[g];
    const double rho = 101325.0 * std::pow(T / 288.15, 9.80665 / (0.0065 * 287.05287)) / (287.05287 * T);
    const double cl = 78000.0 * 9.80665 * std::cos(all.gamma_rad[g]) /
                      (0.5 * rho * all.tas_mps[g] * all.tas_mps[g] * 122.6);
    if (cl > 0.5) {
      EXPECT_EQ(g, expected) << "the high-lift points are a leading run";
      ++expected;
    }
  }
  ASSERT_GT(expected, 5u);
  ASSERT_LT(expected + 10, all.size());
  ASSERT_EQ(clean.size(), all.size() - expected);
  EXPECT_NEAR(clean.t0_epoch_s, all.t0_epoch_s + all.time_s[expected], 1e-9);
  EXPECT_EQ(clean.dropped.CountOf("grid points flown with flaps or slats out (C_L above 0.50 at MTOW)"),
            static_cast<int>(expected));
  bool stated = false;
  for (const auto& a : clean.assumptions) stated |= a.find("clean configuration: grid points") != std::string::npos;
  EXPECT_TRUE(stated);
  // A limit of 0 keeps every point; so does a limit no point reaches.
  PreprocessOptions keep = on;
  keep.max_clean_lift_coefficient = 0.0;
  EXPECT_EQ(Preprocess(raw, keep).size(), all.size());
  keep.max_clean_lift_coefficient = 0.9;
  EXPECT_EQ(Preprocess(raw, keep).size(), all.size());
  // A limit that would drop clean flight, or a negative mass, is refused.
  std::string why;
  PreprocessOptions bad = on;
  bad.max_clean_lift_coefficient = 0.3;
  EXPECT_FALSE(bad.Validate(&why));
  EXPECT_NE(why.find("max_clean_lift_coefficient"), std::string::npos);
  bad = on;
  bad.clean_check_max_mass_kg = -1.0;
  EXPECT_FALSE(bad.Validate(&why));
}

TEST(Preprocess, TooShortSegment) {
  PreprocessOptions o;
  o.climb_ceiling_ft = 3200;  // 61 m at 11 m/s: about 7 grid points
  ExpectDataError([&] { Preprocess(MakeRaw(Synth{}), o); }, "synthetic.csv: no usable climb segment: ");
}

TEST(Preprocess, BundledExamples) {
  struct Case { const char* file; size_t grid; const char* source; };
  // Grid sizes: crossing times in the real-flight manifest (test/data/real/manifest.csv: B744 06:02:50-06:06:10
  // = 200 s / 10 s + 1 = 21 points; A319 14:19:36-14:22:33 = 178 points).
  const Case cases[] = {
      {"B744_7c4779_202007220528_climb.csv", 21, "groundspeed"},
      {"A319_3944e4_202110071409_climb.csv", 178, "groundspeed"},
      {"../recorder/A320_qar2023_climb.csv", 198, "tas"},
      {"../recorder/A320_qar2023_climb_adsb.csv", 198, "groundspeed"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const auto raw = io::ReadTrajectoryCsv(test::SourcePath(std::string("data/examples/") + c.file));
    const FlightSeries s = Preprocess(raw);
    EXPECT_EQ(s.size(), c.grid);
    EXPECT_STREQ(ToString(s.airspeed_source), c.source);
    for (size_t i = 0; i < s.size(); ++i) {
      ASSERT_TRUE(std::isfinite(s.vs_mps[i]) && std::isfinite(s.accel_mps2[i]) && std::isfinite(s.gamma_rad[i]));
      ASSERT_GT(s.tas_mps[i], 60.0);
    }
    // Smoothed vs agrees with the broadcast vertical rate to ~1 m/s (ADS-B rates are coarse).
    std::vector<double> e;
    for (size_t i = 0; i < s.size(); ++i) e.push_back(s.vs_mps[i] - s.vs_obs_mps[i]);
    EXPECT_LT(Rms(e), 2.0);
  }
  const auto qar = Preprocess(io::ReadTrajectoryCsv(test::SourcePath("data/recorder/A320_qar2023_climb.csv")));
  ASSERT_EQ(qar.mass_obs_kg.size(), qar.size());
  EXPECT_NEAR(qar.mass_obs_kg.front(), 69509, 5);  // README: 69,509 kg at 3,000 ft
}

TEST(Preprocess, FullFlightClimbIndex) {
  // The belevingsvlucht has six climbs through 3,000-10,000 ft; the manifest puts the sixth
  // crossing at 19:14:00-19:20:50 UTC (2018-05-30 19:14:00 = 17681 days + 69240 s).
  const auto raw = io::ReadTrajectoryCsv(test::SourcePath("test/data/real/B738_484506_201805301521_full.csv"));
  PreprocessOptions o;
  o.climb_index = 5;
  const FlightSeries s = Preprocess(raw, o);
  EXPECT_DOUBLE_EQ(s.t0_epoch_s, 17681.0 * 86400 + 69240);
  EXPECT_EQ(s.size(), 411u);
  o.climb_index = 6;
  ExpectDataError([&] { Preprocess(raw, o); }, "climb 6 through 3000-10000 ft requested, the file has 6");
}

}  // namespace
}  // namespace ste::trajectory
