// Trajectory data as the estimator sees it: raw rows converted to SI, and the
// preprocessed climb segment on a uniform time grid.
#pragma once

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "ste/trajectory/drop_counts.h"

namespace ste::trajectory {

// numeric_limits, not std::nan(""): std::nan is not constexpr (GCC folds it, clang rejects it).
inline constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

// The phases of a flight (phases.h cuts a whole flight into them).
enum class FlightPhase {
  kGround,
  kInitialClimb,  // climb below 3,000 ft
  kClimb,         // 3,000-10,000 ft: the paper's window
  kClimbHigh,     // above 10,000 ft to the top of climb
  kCruise,
  kLevel,         // a level-off below cruise
  kDescent,       // above 10,000 ft
  kDescentLow,    // 10,000-3,000 ft
  kApproach,      // below 3,000 ft
};

// "ground", "initial-climb", "climb", "climb-high", "cruise", "level",
// "descent", "descent-low", "approach".
const char* ToString(FlightPhase phase);
bool FromString(const std::string& s, FlightPhase* phase);

// One file's rows, in file order after parsing, converted to SI. Optional
// columns are empty vectors when the file lacks them; a missing cell is NaN.
struct RawTrajectory {
  std::string file;                 // path as given by the user
  std::string typecode, icao24, callsign;  // first non-empty value of each column
  std::vector<int> line;            // 1-based source line of each row
  std::vector<double> time_s;       // seconds since the Unix epoch (UTC)
  std::vector<double> altitude_m;   // barometric (pressure) altitude
  std::vector<double> groundspeed_mps;
  std::vector<double> vertical_rate_mps;
  std::vector<double> track_rad;    // clockwise from true north
  // Optional columns.
  std::vector<double> latitude_deg, longitude_deg, geoaltitude_m;
  std::vector<double> tas_mps, cas_mps, mach, heading_rad, temperature_K;
  std::vector<double> roll_rad;     // bank angle, positive right wing down
  std::vector<double> wind_speed_mps, wind_direction_rad;  // direction wind comes FROM
  std::vector<double> mass_kg;      // recorder data (QAR): an observation of the mass
  // Recorder fuel flow as the file gives it [kg/s]: per engine or the total,
  // which the file does not say (PreprocessOptions::fuel_flow_engines).
  std::vector<double> fuel_flow_kg_s;
  DropCounts dropped;                  // rows dropped while reading, by reason
  std::vector<std::string> warnings;   // non-fatal findings, human readable
  // Cells read as missing (NaN) while the row was kept, by reason ("non-finite track", ...).
  std::map<std::string, int> bad_cells;
  size_t size() const { return time_s.size(); }
};

// A preprocessed climb segment on a uniform grid (SI units, time from t0).
// Where a flight's airspeed comes from. A TAS column, or TAS converted from a
// CAS/IAS column through the ISA (with the file's temperature where it has
// one), measure the speed through the air; groundspeed only gives it under a
// no-wind assumption, which the wind effects and checks must know.
enum class AirspeedSource { kTas, kCas, kGroundspeed };

// "tas", "cas", "groundspeed": the names in summary.json and the tools' output.
inline const char* ToString(AirspeedSource s) {
  switch (s) {
    case AirspeedSource::kTas: return "tas";
    case AirspeedSource::kCas: return "cas";
    case AirspeedSource::kGroundspeed: return "groundspeed";
  }
  return "groundspeed";
}

// Whether the airspeed is measured relative to the air (not groundspeed).
inline bool IsAirRelative(AirspeedSource s) { return s != AirspeedSource::kGroundspeed; }

struct FlightSeries {
  std::string file, typecode, icao24, callsign;
  double t0_epoch_s = 0.0;  // epoch time of grid point 0
  double dt_s = 1.0;        // grid step
  std::vector<double> time_s;         // i * dt_s
  // Smoothed states and their derivatives (local polynomial fit).
  std::vector<double> altitude_m;     // pressure altitude
  std::vector<double> tas_mps;        // true airspeed (or path speed, see airspeed_source)
  std::vector<double> accel_mps2;     // d tas / dt
  std::vector<double> vs_mps;         // d altitude / dt
  std::vector<double> gamma_rad;      // flight-path angle asin(vs / tas)
  std::vector<double> track_rate_radps;  // d track / dt; empty if no track column
  // d W / dt of the along-track wind W = groundspeed - TAS (smoothed like the
  // states): the inertial acceleration is accel_mps2 + wind_accel_mps2. Empty
  // unless the airspeed is air-relative and a groundspeed was recorded.
  std::vector<double> wind_accel_mps2;
  // Observations interpolated onto the grid, not smoothed (NaN where missing).
  std::vector<double> altitude_obs_m;
  std::vector<double> tas_obs_mps;
  std::vector<double> vs_obs_mps;     // reported vertical rate; empty if none
  std::vector<double> groundspeed_obs_mps;
  std::vector<double> temperature_obs_K;  // empty if the file has no temperature
  // Load factor n = 1 / cos(roll) from a recorded roll angle, 1 at a missing cell; the
  // lift is n m g cos(gamma). Empty if the file has no roll column.
  std::vector<double> load_factor;
  std::vector<double> mass_obs_kg;        // recorder mass if present
  // Recorded fuel used since the file's first fuel-flow reading, all engines
  // [kg] (trajectory::RecordedFuelUsed), NaN where the record has a long gap.
  // Empty: no fuel flow, or its convention was not stated.
  std::vector<double> fuel_used_obs_kg;
  AirspeedSource airspeed_source = AirspeedSource::kGroundspeed;
  // The phase this series is (kClimb: the paper's window), and the flight it
  // belongs to: series of one whole flight share flight_key (its file), and
  // the model ties their masses by the fuel burned between them. Empty: a
  // flight of its own.
  FlightPhase phase = FlightPhase::kClimb;
  std::string flight_key;
  // Steps whose energy balance is left out of the fit (non-zero), their
  // trajectory still fitted: drag the polar cannot explain in a descent
  // (fit/descent_check.h). Empty: none.
  std::vector<char> energy_excluded;
  bool EnergyExcluded(size_t t) const { return t < energy_excluded.size() && energy_excluded[t] != 0; }
  std::vector<std::string> assumptions;    // stated in the output
  DropCounts dropped;                      // rows dropped (reading + preprocessing), by reason
  std::vector<std::string> warnings;
  size_t size() const { return time_s.size(); }
};

// obs[t] where the series has a finite value there, else fallback (observation
// series may be empty or hold NaN where nothing was observed).
// Whether the series' recorded fuel used is known at every step.
inline bool HasRecordedFuel(const FlightSeries& f) {
  if (f.fuel_used_obs_kg.size() != f.size() || f.fuel_used_obs_kg.empty()) return false;
  for (double v : f.fuel_used_obs_kg)
    if (!std::isfinite(v)) return false;
  return true;
}

inline double ObservedOr(const std::vector<double>& obs, size_t t, double fallback) {
  return (t < obs.size() && std::isfinite(obs[t])) ? obs[t] : fallback;
}

}  // namespace ste::trajectory
