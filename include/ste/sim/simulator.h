// Forward point-mass climb simulator with an ADS-B-like observation model and
// switchable unmodelled effects. It shares the library's physics (IsaAtmosphere,
// TurbofanThrust::Climb in its exact form, the quadratic drag polar) so that
// flights simulated from a known polar test whether the estimator recovers it.
//
//   const auto& db = ste::aircraft::AircraftDatabase::Builtin();
//   ste::aircraft::AircraftSpec ac = db.Find("B744");
//   ste::sim::SimOptions opt;
//   opt.typecode = "B744"; opt.cd0 = 0.021; opt.oswald_e = 0.816; opt.mass_kg = 300000;
//   opt.seed = 7;
//   std::string why;
//   if (!ste::sim::ParseEffect("wind=25", &opt.effects, &why)) ...;   // 25 kt tailwind at 10 000 ft
//   ste::sim::SimulatedFlight f = ste::sim::SimulateClimb(ac, opt);
//   // f.observed: RawTrajectory as the CSV reader would return it; f.truth: per-step truth.
//
// Physics (all SI, pressure altitude h, true airspeed V, mass m, heading psi):
//   thrust     T = thrust_factor (1 - derate) Tmax(V, h, VS, dT)        TurbofanThrust::Climb, kExact
//   lift       C_L = n m g cos(gamma) / (q S),  n = 1 / cos(bank)        paper eq. 12 with load factor
//   drag       D = q S (C_D0 [+ dC_D0 flaps] + k [k_flaps] C_L^2),  k = 1 / (pi A e)
//   energy     (T - D) V = m V (a + a_w) + m g VS                       paper eq. 9, plus wind shear
//   where VS = dz/dt is the *geometric* climb rate, dz/dh = T_true / T_isa(h) (hydrostatics: with an
//   ISA deviation a pressure-altitude foot is longer or shorter), gamma = asin(VS / V), a = dV/dt and
//   a_w = cos(gamma) * (dW/dt . air-velocity direction) the inertial term of a wind that changes with
//   altitude (zero without the wind effect, or with Effects::wind_shear_inertia = false).
//   The split between a and VS comes from the speed schedule: while CAS is held, V = V(CAS, h, dT)
//   and a = (dV/dh) dh/dt (dV/dh exact, by automatic differentiation of CasToTas), which is BADA's
//   energy-share factor f = [1 + (V/g)(dV/dz)]^-1 generalised; while accelerating, a fixed share f of
//   the excess power (T - D) V goes to climbing. T and D depend on VS and gamma, so every evaluation
//   solves the balance by fixed-point iteration (to 1e-13 rad). Integration: classical RK4 at
//   integration_dt_s, segment switches located inside a step by bisection; during a CAS hold V is
//   re-projected onto V(CAS, h) after each step (exact CAS hold).
//   Horizontal motion: flat earth around the start point, ground velocity = V cos(gamma) along the
//   heading + wind vector; turn rate g tan(bank) / V (coordinated turn). Gravity g = kG0_mps2.
//
// Thread safety: all functions are pure (no global state); deterministic from SimOptions::seed.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/model_options.h"
#include "ste/trajectory/flight.h"

namespace ste::sim {

// The radius of the simulator's flat earth around the start point (positions).
inline constexpr double kFlatEarthRadius_m = 6371000.0;

// ---------------------------------------------------------------------------------------------
// Speed schedule.

enum class SpeedSegmentKind {
  kHoldCas,     // hold the CAS reached so far (cas_mps) until pressure altitude end_alt_m
  kAccelerate,  // accelerate to cas_mps, spending climb_share of the excess power on climbing
};
const char* ToString(SpeedSegmentKind kind);
bool FromString(const std::string& s, SpeedSegmentKind* kind);

struct SpeedSegment {
  SpeedSegmentKind kind = SpeedSegmentKind::kHoldCas;
  double cas_mps = 0.0;  // kHoldCas: the CAS held; kAccelerate: the target CAS (segment ends there)
  double end_alt_m = std::numeric_limits<double>::infinity();  // kHoldCas only; inf = to the end
  double climb_share = 0.5;  // kAccelerate only: f in (0, 1); m g VS = f (T - D) V

  static SpeedSegment Hold(double cas_mps, double end_alt_m);
  static SpeedSegment Accelerate(double target_cas_mps, double climb_share);
};

// A CAS schedule: the aircraft starts at initial_cas_mps and runs through the segments in order
// (the last segment lasts until the end of the simulation).
//
// Default() (type independent, documented in the report and in truth.json):
//   hold 185 kt CAS to 3 000 ft      initial climb with clean wing (a simulator simplification)
//   accelerate to 250 kt, f = 0.5    ends around 4 000-5 000 ft for airliners at climb thrust
//   hold 250 kt CAS to 10 000 ft     the ICAO/FAA 250 kt speed limit below FL100
//   accelerate to 300 kt, f = 0.4    the acceleration after FL100
//   hold 300 kt CAS                  to the end of the simulation
// Randomised(): initial CAS U[175, 200] kt, acceleration altitude U[2 500, 4 000] ft, climb share
//   U[0.4, 0.7], climb CAS U[245, 255] kt, FL100 acceleration at U[10 000, 10 300] ft to
//   U[290, 320] kt with share U[0.3, 0.5].
struct SpeedSchedule {
  double initial_cas_mps = 0.0;
  std::vector<SpeedSegment> segments;

  static SpeedSchedule Default();
  // Draws use the caller's engine state only (deterministic for a given seed).
  static SpeedSchedule Randomised(uint64_t seed);
  // Holds must hold the CAS reached before them; accelerations must increase CAS with
  // 0 < climb_share < 1; hold altitudes must increase; at least one segment.
  bool Validate(std::string* why) const;
  // The schedule with every CAS limited to max_cas_mps (accelerations that no longer increase
  // CAS dropped, holds merged). SimulateFleet caps at VMO - 10 kt of the type.
  SpeedSchedule Capped(double max_cas_mps) const;
  std::string Describe() const;  // e.g. "hold 185 kt to 3000 ft; accelerate to 250 kt (f=0.50); ..."
};

// ---------------------------------------------------------------------------------------------
// Observation model (ADS-B-like).

// Which data stream the `lag` effect delays.
enum class LagStream {
  kVelocity,      // groundspeed, track and vertical_rate (one ADS-B airborne-velocity message)
  kVerticalRate,  // vertical_rate only
  kGroundspeed,   // groundspeed only
  kAltitude,      // barometric altitude only
};
const char* ToString(LagStream s);
bool FromString(const std::string& s, LagStream* out);

// Defaults: noise well below the quantisation step except for vertical rate, whose broadcast
// value is visibly noisier than its 64 ft/min step in real data.
struct ObservationOptions {
  double interval_jitter_s = 0.2;  // update interval = obs_interval_s + U(-jitter, +jitter)
  double gap_probability = 0.01;   // per update: probability that a gap follows
  double gap_min_s = 3.0, gap_max_s = 8.0;  // gap length (extra silence) U[min, max]
  bool quantise = true;            // false: report noisy values unrounded (tests)
  // Gaussian noise (1 sigma) added before quantisation.
  double sigma_altitude_ft = 3.0;
  double sigma_groundspeed_kt = 0.3;
  double sigma_vertical_rate_fpm = 30.0;
  double sigma_track_deg = 0.1;
  double sigma_position_m = 3.0;
  double sigma_tas_kt = 0.3;
  double sigma_temperature_K = 0.2;
  // Quantisation steps.
  double altitude_step_ft = 25.0, groundspeed_step_kt = 1.0, vertical_rate_step_fpm = 64.0;
  double track_step_deg = 1.0, tas_step_kt = 1.0, temperature_step_K = 0.25;
  double roll_step_deg = 45.0 / 256.0;  // Mode S BDS 5,0 roll angle resolution; no noise added
  // Optional Mode-S (EHS) columns.
  bool tas = false;          // TAS [kt]
  bool temperature = false;  // static air temperature [K]
  bool roll = false;         // roll angle [deg]
  bool Validate(std::string* why) const;
};

// ---------------------------------------------------------------------------------------------
// Unmodelled effects (all off by default).

// Effect strings: "<name>=<magnitude>[,<key>=<value>...]". Names, magnitude units and keys:
//   wind=<kt>          along-track wind at the reference altitude, linear in pressure altitude
//                      w(h) = w_ref h / h_ref; positive = tailwind on the initial course; the wind
//                      blows in a fixed direction. keys: ref_ft (default 10000), inertia (1|0:
//                      include the wind-shear inertial term, default 1)
//   temperature=<K>    ISA deviation added to SimOptions::dT_K (density, Mach, thrust, climb rate)
//   derate=<fraction>  thrust reduction: T = thrust_factor (1 - derate) Tmax; 0 <= derate < 1
//   thrust=<factor>    thrust level of the engines above (or below) the model: T = thrust_factor factor
//                      (1 - derate) Tmax; 0.5 <= factor <= 2 (real climbs: docs/model.md "Thrust level")
//   bank=<deg>         one coordinated turn of this bank angle; keys: duration (s, default 60),
//                      roll_rate (deg/s, default 5; 0 = instant); starts when a random pressure
//                      altitude U[15 %, 55 %] of the way from start to end altitude is crossed
//   config=<dCD0>      flaps extended below the retraction altitude: C_D0 + dCD0 (paper Table III:
//                      0.02 take-off flaps); keys: alt_ft (default 4000), k (factor on k below it,
//                      default 1: the paper's assumption that flaps leave k unchanged)
//   fuelburn=<mult>    mass decreases at mult * n_engines * ICAO climb-out fuel flow * T / T_co,
//                      T_co = 0.85 n_engines F00 (ICAO climb-out = 85 % rated thrust)
//   lag=<s>            one stream reported this many seconds late; key stream (velocity |
//                      vertical_rate | groundspeed | altitude, default velocity)
struct Effects {
  double wind_ref_mps = 0.0;             // tailwind at wind_ref_alt_m
  double wind_ref_alt_m = 3048.0;
  bool wind_shear_inertia = true;
  double temperature_dT_K = 0.0;
  double derate = 0.0;
  double thrust_level = 1.0;
  double bank_rad = 0.0;
  double bank_duration_s = 60.0;         // at full bank, between roll-in and roll-out
  double bank_roll_rate_radps = 5.0 * 0.017453292519943295;
  double config_dcd0 = 0.0;
  double config_retract_alt_m = 4000.0 * 0.3048;
  double config_k_factor = 1.0;
  double fuelburn = 0.0;
  double lag_s = 0.0;
  LagStream lag_stream = LagStream::kVelocity;

  bool any() const;
  std::vector<std::string> ActiveNames() const;  // in vocabulary order
  bool Validate(std::string* why) const;
};

// The effect vocabulary, in order: wind, temperature, derate, thrust, bank, config, fuelburn, lag.
const std::vector<std::string>& EffectNames();

// Parses one effect string into *effects (other fields untouched).
// @return false with *why (naming the string, the problem and the vocabulary) on a bad spec.
bool ParseEffect(const std::string& spec, Effects* effects, std::string* why);

// ---------------------------------------------------------------------------------------------
// Simulation.

// Below this a slow climb is an acceleration or a level-off of the schedule,
// not the aircraft's ceiling (SimOptions::level_off_roc_fpm).
inline constexpr double kLevelOffFloor_ft = 12000.0;

struct SimOptions {
  std::string typecode;  // must match the AircraftSpec passed to SimulateClimb (checked)
  aircraft::EngineChoice engine = aircraft::EngineChoice::kDefault;  // recorded; the spec decides
  double cd0 = 0.02, oswald_e = 0.8;  // true clean polar
  double mass_kg = 0.0;               // initial mass
  double thrust_factor = 1.0;         // the aircraft's normal climb setting, fraction of Tmax
  double dT_K = 0.0;                  // ISA deviation of the day
  // Noise on the drag coefficient, C_D = C_D0 + k C_L^2 + eps(t), eps ~ N(0, cd_noise_sd^2)
  // drawn afresh every cd_noise_interval_s and held in between: the Delta C_D
  // noise the STE model assumes (sigma_cd), for calibration studies. 0: none.
  double cd_noise_sd = 0.0, cd_noise_interval_s = 1.0;
  double start_alt_ft = 1500.0, end_alt_ft = 11500.0;  // pressure altitudes
  double integration_dt_s = 0.1;
  double obs_interval_s = 1.0;        // mean update interval
  double max_duration_s = 7200.0;     // safety stop: throws if the end altitude is not reached
  // > 0: above kLevelOffFloor_ft a climb holding its speed (not in an
  // acceleration of the schedule) that falls below this rate [ft/min] ends there, as a flight too heavy for its planned altitude cruises lower
  // (options.end_alt_ft of the result is then where it levelled off); 0: the
  // end altitude must be reached.
  double level_off_roc_fpm = 0.0;
  ObservationOptions obs;
  Effects effects;
  SpeedSchedule schedule = SpeedSchedule::Default();
  uint64_t seed = 0;
  double start_epoch_s = 1527693698.0;  // 2018-05-30 15:21:38 UTC; rounded to whole seconds
  double start_lat_deg = 52.3086, start_lon_deg = 4.7639;  // Amsterdam Schiphol
  double start_heading_deg = 240.0;   // initial heading (= track without wind), clockwise from N
  std::string icao24, callsign;       // empty: derived from the seed
  bool Validate(std::string* why) const;
};

// Truth at every integration step (index 0 = start). SI units.
struct TruthSeries {
  std::vector<double> time_s;           // epoch seconds
  std::vector<double> altitude_m;       // pressure altitude h
  std::vector<double> height_m;         // geometric height above the start point's pressure level
                                        // plus start_alt (z, integrates VS)
  std::vector<double> tas_mps, cas_mps, mach;
  std::vector<double> vs_mps;           // geometric climb rate dz/dt (enters eq. 9)
  std::vector<double> hdot_mps;         // pressure-altitude rate dh/dt (what ADS-B reports)
  std::vector<double> accel_mps2;       // dV/dt
  std::vector<double> wind_accel_mps2;  // a_w: wind-shear inertial term along the air velocity
  std::vector<double> gamma_rad;        // air-relative flight-path angle, asin(VS / V)
  std::vector<double> mass_kg, fuel_flow_kg_s;
  std::vector<double> thrust_N, thrust_max_N, drag_N;
  std::vector<double> cl, cd, cd0, k;   // cd0, k: the effective values (flaps included)
  std::vector<double> load_factor, bank_rad, heading_rad, track_rad, groundspeed_mps;
  std::vector<double> wind_along_mps;   // wind component along the heading (tailwind > 0)
  std::vector<double> wind_cross_mps;   // wind component to the right of the heading
  std::vector<double> temperature_K, density_kgpm3;
  std::vector<double> latitude_deg, longitude_deg;
  std::vector<int> segment;             // index into the speed schedule's segments
  size_t size() const { return time_s.size(); }
};

// The effect parameters actually used in one flight (randomised parts resolved).
struct EffectRecord {
  Effects effects;
  double total_dT_K = 0.0;                 // SimOptions::dT_K + effects.temperature_dT_K
  double thrust_factor_effective = 1.0;    // thrust_factor * (1 - derate)
  double bank_trigger_alt_m = kNaN();      // bank: altitude that started the turn
  double bank_start_s = kNaN(), bank_end_s = kNaN();  // epoch: roll-in start / roll-out end
  double config_retract_time_s = kNaN();   // epoch time of flap retraction (NaN: never extended)
  double fuel_burnt_kg = 0.0;
  static double kNaN() { return std::numeric_limits<double>::quiet_NaN(); }
};

struct SimulatedFlight {
  trajectory::RawTrajectory observed;  // SI, epoch seconds, missing = NaN (like ReadTrajectoryCsv)
  TruthSeries truth;
  EffectRecord effects;
  SpeedSchedule schedule;
  SimOptions options;                  // as used (icao24/callsign filled)
  double k = 0.0;                      // true clean k = 1 / (pi A e)
  // Truth interpolated (linearly, in time) at the observation times: mass [kg].
  std::vector<double> mass_at_obs_kg;
};

// Simulates one climb from start_alt_ft to the first integration step above end_alt_ft.
// @throw std::invalid_argument if opt.Validate fails or opt.typecode differs from ac.typecode.
// @throw std::runtime_error if the aircraft cannot fly the schedule (T <= D, or VS >= V) or
//        max_duration_s is exceeded (message names time, altitude, thrust and drag).
SimulatedFlight SimulateClimb(const aircraft::AircraftSpec& ac, const SimOptions& opt);

// A whole flight (whole_flight.h): the climb to cruise_alt_ft, a cruise of
// cruise_s and an idle descent to end_alt_ft at idle_thrust_level times
// OpenAP's idle thrust, first at the cruise Mach, then at descent_cas_kt.
struct WholeFlightOptions {
  double cruise_alt_ft = 28000.0;
  double cruise_s = 1200.0;
  double descent_cas_kt = 290.0;
  double end_alt_ft = 9000.0;
  double idle_thrust_level = 1.0;
  // > 0: a flight whose climb, holding its speed above kLevelOffFloor_ft,
  // falls below this rate [ft/min] levels off there and cruises at that
  // altitude (300: the residual rate that defines a jet's ceiling); 0: it must
  // reach cruise_alt_ft, else the simulation fails. Off by default: the
  // simulator's maximum-climb thrust is the uncalibrated model's, under which
  // most climbs above FL200 are slower than a real aircraft's.
  double level_off_rate_fpm = 0.0;
  bool Validate(std::string* why) const;
};

// The observation model of SimulateClimb applied to out->truth, a truth on the
// uniform grid of out->options.integration_dt_s (e.g. a whole flight the
// caller continued): replaces out->observed and out->mass_at_obs_kg, with the
// draws of out->options.seed.
void ObserveTruth(const aircraft::AircraftSpec& ac, SimulatedFlight* out);

struct FleetOptions {
  std::string typecode;
  aircraft::EngineChoice engine = aircraft::EngineChoice::kDefault;
  int n_flights = 10;
  uint64_t seed = 0;
  double cd0 = kUseDatabase(), oswald_e = kUseDatabase();  // NaN: AircraftSpec openap values
                                                           // if present, else 0.02 / 0.8
  // Mass range for the uniform initial-mass draw; NaN: OEW + [0.3, 0.8] (MTOW - OEW), i.e. from
  // a light (short-haul, little payload) to a heavy (long-haul) take-off mass, staying clear of
  // both OEW (impossible) and MTOW (rare).
  double mass_min_kg = kUseDatabase(), mass_max_kg = kUseDatabase();
  bool randomise_schedule = true;   // false: every flight flies base.schedule
  bool randomise_heading = true;    // initial heading U[0, 360) deg
  double flight_spacing_s = 3600.0; // flight i starts at base.start_epoch_s + i * spacing
  SimOptions base;  // everything else (thrust factor, dT, altitudes, observation, effects)
  bool whole_flight = false;  // climb, cruise and idle descent (whole_flight.h)
  WholeFlightOptions whole;
  bool Validate(std::string* why) const;
  static double kUseDatabase() { return std::numeric_limits<double>::quiet_NaN(); }
};

// The seed of flight `index` of a fleet seeded with `seed` (independent of n_flights).
uint64_t FlightSeed(uint64_t seed, int index);

// n flights of one type: per-flight mass and (optionally) schedule and heading randomised from
// FlightSeed(seed, i), the same true polar for all; schedules capped at the type's VMO - 10 kt. Flight i is identical whatever n_flights.
// @throw aircraft::UnknownAircraftError for an unknown type; std::invalid_argument on bad options.
std::vector<SimulatedFlight> SimulateFleet(const FleetOptions& opt);
// Same, with an explicit aircraft (e.g. from another database).
std::vector<SimulatedFlight> SimulateFleet(const aircraft::AircraftSpec& ac, const FleetOptions& opt);
// Flight `index` of the fleet alone (what SimulateFleet returns at that index; index may be
// >= n_flights). Lets callers stream large fleets without holding every truth series.
SimulatedFlight SimulateFleetFlight(const aircraft::AircraftSpec& ac, const FleetOptions& opt, int index);

// Resolved defaults of a fleet (what SimulateFleet uses).
double DefaultCd0(const aircraft::AircraftSpec& ac);
double DefaultOswald(const aircraft::AircraftSpec& ac);
// The true e ste_sim simulates by default: the centre of the fit's prior of e
// (its mean, or the midpoint of a flat prior on [e_min, e_max]; by default
// ste_fit's), so that fitting simulated flights with default options starts
// with the truth where the prior puts it: a climb does not identify e, so a
// truth far from the prior is not recovered (the prior pulls it).
double OswaldInsideFitPrior(const model::ModelOptions& fit = model::ModelOptions());
void DefaultMassRange(const aircraft::AircraftSpec& ac, double* min_kg, double* max_kg);

}  // namespace ste::sim
