// Writing a RawTrajectory as a trajectory CSV in the input format that
// ReadTrajectoryCsv reads (the `traffic` / OpenSky export; see
// io/trajectory_csv.h): the inverse of the reader's unit conversion.
//
//   ste::sim::SimulatedFlight f = ste::sim::SimulateClimb(ac, opt);
//   ste::io::WriteTrajectoryCsv(f.observed, "out/B744_sim7_0.csv");   // atomic
//
// Columns, in this order, each only if the trajectory has it (required ones always):
//   timestamp      ISO 8601 UTC "2018-05-30 15:21:38+00:00"; if any time has a fraction of a
//                  second, every row gets milliseconds ("15:21:38.200+00:00"), or microseconds
//                  if a time is not on the 1 ms grid
//   icao24, callsign, typecode   (the trajectory's single values, on every row)
//   latitude, longitude [deg]    (optional)
//   altitude [ft]                barometric (pressure) altitude
//   geoaltitude [ft]             (optional)
//   groundspeed [kt], track [deg], vertical_rate [ft/min]   (groundspeed/track/vertical_rate optional)
//   TAS [kt], temperature [K], roll [deg]   (optional)
// Numbers: 12 significant digits, integral values with ".0" (as pandas writes floats), so
// quantised ADS-B values read as "1250.0", "231.0", "-64.0"; a NaN cell is empty.
// Other optional RawTrajectory columns (CAS, Mach, heading, wind, mass) are not written.
#pragma once

#include <ostream>
#include <string>

#include "ste/trajectory/flight.h"

namespace ste::io {

// Writes `traj` to `path` atomically (io::AtomicFile).
// @throw std::invalid_argument if column lengths differ from time_s.
// @throw io::DataError (ErrorKind::kCantCreate) if the file cannot be written.
void WriteTrajectoryCsv(const trajectory::RawTrajectory& traj, const std::string& path);

// Same, to a stream (no atomicity).
void WriteTrajectoryCsv(const trajectory::RawTrajectory& traj, std::ostream& out);

// "2018-05-30 15:21:38+00:00" for an epoch time; decimals = 0, 3 or 6 digits of the second.
std::string FormatIsoTimestamp(double epoch_s, int decimals = 0);

// A CSV number as described above ("1250.0", "74.1098555569", "" for NaN).
std::string FormatCsvNumber(double v);

}  // namespace ste::io
