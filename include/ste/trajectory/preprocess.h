// Preprocessing: a RawTrajectory (one file, SI) -> the climb segment on a uniform
// time grid with smoothed states and derivatives (FlightSeries).
//
//   ste::trajectory::PreprocessOptions opts;          // 3,000-10,000 ft, auto grid step
//   std::string why;
//   if (!opts.Validate(&why)) ...                      // configuration error
//   ste::trajectory::FlightSeries s = ste::trajectory::Preprocess(raw, opts);
//
// Steps (each drop counted in FlightSeries::dropped by reason):
//  1. rows without time, altitude or airspeed; rows outside the physical domain of a
//     transport aircraft in a climb (altitude outside [-1,500 ft, 51,000 ft], airspeed outside
//     (50 kt, 700 kt), a reported vertical rate beyond +-15,000 ft/min, a temperature outside
//     [173 K, 340 K], a roll beyond +-60 deg); altitude
//     spikes (> 500 ft off a detrended 7-row running median, or a jump between consecutive
//     rows faster than 15,000 ft/min), vertical-rate spikes (> 3,000 ft/min off the 7-row
//     running median), airspeed spikes (> 30 kt off a detrended 7-row running median).
//     Altitudes reported 1 ft below a multiple of 25 ft in 25-ft-quantised files are
//     raised by 1 ft (a known rounding artefact of the feeds).
//  2. the climb: from the last row at or below the floor to the first row at or above the
//     ceiling after it, on a 5-row running median of altitude; or the rows of a time segment
//     (PreprocessOptions::segment_start_s, a phase of a whole flight).
//  3. a uniform grid over it; grid points inside a gap longer than max_gap_s are not
//     interpolated: the segment is cut there and the longest piece kept.
//  4. local polynomial fits (smoothing.h) on the raw cleaned samples for altitude, airspeed
//     and unwrapped track: altitude_m, vs_mps, tas_mps, accel_mps2, gamma_rad, track_rate_radps.
//     With the aircraft given (lift_check_*), grid points whose lift coefficient would exceed 3
//     even at OEW are dropped: no transport wing flies them.
//  5. observations linearly interpolated onto the grid (the *_obs_* fields), and the
//     load factor 1 / cos(roll) of a roll column (FlightSeries::load_factor).
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "ste/io/errors.h"
#include "ste/trajectory/flight.h"

namespace ste::trajectory {

// Lift coefficient of a grid point with the aircraft at its lightest (OEW): a transport wing
// reaches at most about 2.5-2.8 with take-off flaps, so a state needing more than 3 at OEW
// (too slow for the altitude, or a wrong speed unit) cannot be flown.
inline constexpr double kMaxLiftCoefficient = 3.0;
// Lowest accepted limit of the clean-configuration check: a clean climb at 250 kt and MTOW
// needs C_L 0.6-0.8 (wing loadings 630-810 kg/m^2), so a limit below 0.5 would drop clean flight.
inline constexpr double kMinCleanLiftCoefficient = 0.5;

struct PreprocessOptions {
  double climb_floor_ft = 3000.0;    // climb window, pressure altitude
  double climb_ceiling_ft = 10000.0;
  int climb_index = 0;               // which climb through the window (0 = the first)
  // A segment given by time instead of the climb search of step 2: the rows
  // with epoch time in [segment_start_s, segment_end_s], e.g. one phase of
  // SegmentPhases (phases.h). NaN (the default): the climb window above.
  // segment_name names it in the assumptions and errors ("descent").
  double segment_start_s = std::numeric_limits<double>::quiet_NaN();
  double segment_end_s = std::numeric_limits<double>::quiet_NaN();
  std::string segment_name;
  bool has_time_segment() const { return !std::isnan(segment_start_s) || !std::isnan(segment_end_s); }
  double grid_step_s = 0.0;          // 0 = auto: median sampling interval rounded to whole s, >= 1
  // Full width of the local polynomial window. 25 ft quantisation is uniform noise of
  // sigma = 25/sqrt(12) ft = 2.2 m, roughly white at 1 s sampling while climbing (the
  // altitude moves one or more steps per sample). A centred fit's derivative then has
  // sigma_vs = sigma / sqrt(sum t_k^2) (even terms are orthogonal to t), sum t_k^2 =
  // dt^2 m(m+1)(2m+1)/3 ~ W^3 / (12 dt): for dt = 1 s, W = 20 s (m = 10, 770 s^2) that is
  // 2.2 / sqrt(770) = 0.079 m/s (16 ft/min), under 1 % of a 2,000 ft/min climb, where
  // W = 10 s gives 0.21 m/s and W = 30 s 0.044 m/s. Airspeed quantised to 1 kt (sigma
  // 0.15 m/s) gives 0.0054 m/s^2 of acceleration noise at W = 20 s. A wider window costs bias
  // from the third derivative (c3 * sum t^4 / sum t^2 ~ c3 * 3 W^2 / 20 for order 2), which
  // grows as W^2 and smears the level-offs of stepped climbs; 20 s balances the two. Sparse
  // data widen the window to (poly_order + 2) sampling intervals (40 s for 10 s data) so
  // every fit keeps spare samples. preprocess_test.cc checks these noise levels.
  double smoothing_window_s = 20.0;
  int poly_order = 2;                // 2 or 3 (1 is allowed but gives no acceleration of vs)
  double max_gap_s = 30.0;           // longer gaps cut the segment; the longest piece is kept
  bool use_tas_column = true;        // use a TAS column when the file has one
  // With TAS and groundspeed both present: the rate of the along-track wind,
  // dW/dt with W = groundspeed - TAS (FlightSeries::wind_accel_mps2), which the
  // energy balance needs besides dTAS/dt (docs/model.md, "Wind shear").
  bool wind_shear_from_groundspeed = true;
  // Scale of the spike thresholds (500 ft, 15,000 ft/min, 3,000 ft/min, 30 kt); 0 disables
  // outlier removal (domain guard still applies).
  double outlier_threshold = 1.0;
  bool fix_quantisation_artefact = true;  // raise x24 ft values to x25 in 25-ft-quantised files
  int min_grid_points = 10;          // fewer grid points -> DataError "no usable climb segment"
  // The aircraft for the lift check of step 4: wing area and the lightest mass (OEW); 0 = no
  // check (the type is unknown). fit::LoadFlights sets them from each flight's type.
  double lift_check_wing_area_m2 = 0.0;
  double lift_check_min_mass_kg = 0.0;
  // Clean configuration: the drag polar C_D0 + k C_L^2 is the clean wing's, but a climb
  // through 3,000 ft is often still retracting its flaps and slats. A clean wing reaches
  // C_L,max of about 1.5 at these Mach numbers and is not flown below 1.3 times its stall
  // speed (the minimum clean speed), so C_L <= 1.5 / 1.3^2 = 0.89 in clean flight. A grid
  // point whose C_L would exceed max_clean_lift_coefficient even at the heaviest mass
  // (clean_check_max_mass_kg, the MTOW) is flown with high lift devices out and is dropped;
  // the longest run of the others is fitted. At MTOW the check never drops a clean point of
  // a heavy aircraft; it may drop a few of a light one flying near its minimum clean speed.
  // 0 for either = no check (fit::LoadFlights sets the mass from the type).
  double clean_check_max_mass_kg = 0.0;
  double max_clean_lift_coefficient = 0.9;
  // The engines each value of a fuel-flow column stands for: 1 for a total,
  // the aircraft's engine count for a per-engine record; 0 = the column is not
  // used. Files rarely say which (fit::FuelFlowConvention); with it the series
  // carries the fuel used (FlightSeries::fuel_used_obs_kg).
  double fuel_flow_engines = 0.0;

  // false with *why for an empty or inverted climb window or one outside [-1,500 ft,
  // 51,000 ft], negative steps/windows, an order outside 1..3, max_gap_s below the grid step,
  // and so on.
  bool Validate(std::string* why) const;
};

// @param raw   one file's rows (ReadTrajectoryCsv); times strictly increasing
// @param opts  must satisfy opts.Validate()
// @return the climb segment on a uniform grid; dropped = reader's + preprocessing's
//         counts; assumptions state the window, grid, smoothing and airspeed source.
// @throw io::DataError  (ErrorKind::kData, file = raw.file) no climb through the window ("no climb
//        through 3000-10000 ft: altitude range 224-2400 ft"), no speed values, or fewer than
//        min_grid_points usable grid points ("no usable climb segment: ...").
// @throw std::invalid_argument  opts fails Validate().
FlightSeries Preprocess(const RawTrajectory& raw, const PreprocessOptions& opts = {});

}  // namespace ste::trajectory
