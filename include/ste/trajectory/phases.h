// A whole flight cut into its phases: the ground, the climb in three altitude
// bands, level flight (cruise, or a level-off below it), and the descent in
// three bands. Each phase is a run of rows in time order; together they cover
// every airborne row that has a time, an altitude and a vertical speed.
//
//   const std::vector<PhaseSegment> phases = SegmentPhases(raw);
//   for (const PhaseSegment& p : phases) ... ToString(p.phase), p.begin, p.end
//
// The rules, in order (PhaseOptions holds every threshold):
//   1. A row is on the ground below min_airborne_groundspeed_mps (60 kt): no
//      transport aircraft flies that slowly, and ADS-B surface reports do.
//   2. The vertical speed of a row is the median of the recorded vertical rate
//      within +-smoothing_half_window_s (30 s): single reports of +-6,000 ft/min
//      are common in ADS-B and must not split a climb. Without a recorded rate,
//      the altitude's change over the same window.
//   3. A row climbs above +level_vertical_speed_mps (250 ft/min), descends
//      below its negative, and is level between.
//   4. Runs of one motion shorter than min_phase_duration_s (60 s) join the run
//      before them (the first joins the one after), so a step climb's short
//      level-off or a turbulent patch does not fragment a phase.
//   5. A climbing or descending run is cut where its smoothed altitude crosses
//      low_band_top_m (3,000 ft, where the paper's window starts) and
//      high_band_bottom_m (10,000 ft, where it ends and speed is free of the
//      250 kt limit). Climb below 3,000 ft is kInitialClimb, 3,000-10,000 ft
//      kClimb, above kClimbHigh; the descent mirrors it: kDescent above
//      10,000 ft (the idle descent), kDescentLow between, kApproach below.
//   6. A level run is kCruise when its median altitude is at least
//      cruise_altitude_fraction (0.8) of the flight's highest level altitude and
//      it lasts min_cruise_duration_s (5 min); otherwise kLevel (a level-off).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ste/trajectory/flight.h"
#include "ste/units.h"

namespace ste::trajectory {

// FlightPhase and its names: flight.h (a FlightSeries is one phase of a flight).


struct PhaseOptions {
  double min_airborne_groundspeed_mps = 60 * units::kKnot_mps;
  double smoothing_half_window_s = 30;
  double level_vertical_speed_mps = 250 * units::kFootPerMinute_mps;
  double min_phase_duration_s = 60;
  double low_band_top_m = 3000 * units::kFoot_m;
  double high_band_bottom_m = 10000 * units::kFoot_m;
  double cruise_altitude_fraction = 0.8;
  double min_cruise_duration_s = 300;
};

struct PhaseSegment {
  FlightPhase phase;
  size_t begin = 0, end = 0;  // rows [begin, end) of the trajectory
  double start_s = 0, end_s = 0;                 // time of the first and the last row
  double altitude_start_m = 0, altitude_end_m = 0;  // smoothed altitude there
  double duration_s() const { return end_s - start_s; }
};

// The phases of `raw` in time order (rows sorted by time, as the reader
// leaves them). Rows without a time or an altitude are skipped; they fall
// inside the segment around them. Empty for fewer than two usable rows.
std::vector<PhaseSegment> SegmentPhases(const RawTrajectory& raw, const PhaseOptions& options = {});

}  // namespace ste::trajectory
