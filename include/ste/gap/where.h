// Where the gap lies: the excess misfit (misfit minus its reference level per
// step) summed over groups of steps along several dimensions: altitude band,
// flight phase (accelerating or at constant speed), manoeuvre (turning or
// straight, from the track rate), speed band, time within the flight, flight,
// and observation channel. Ranked by share of the total excess.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "ste/gap/misfit.h"

namespace ste::gap {

struct WhereEntry {
  std::string dimension;  // altitude, phase, manoeuvre, speed, time, flight, channel
  std::string range;      // e.g. "4000-5000 ft", "turning", "drag"
  int steps = 0;
  double step_share = 0;  // fraction of all steps in the group
  double share = 0;       // fraction of the total excess misfit in the group
  double excess_per_step = 0;
};

struct WhereOptions {
  double altitude_band_ft = 1000;
  double speed_band_kt = 20;
  double accel_threshold_mps2 = 0.15;  // |dV/dt| above: accelerating
  double turn_threshold_degps = 0.5;   // |track rate| above: turning
  int time_bins = 5;
};

// reference: per-channel reference misfit per step (GapMeasure::channel of the
// simulated set). flight_names: labels of the flights. Entries with a positive
// share, sorted by share (largest first); shares of one dimension sum to 1
// when the total excess is positive.
std::vector<WhereEntry> WhereIsTheGap(const std::vector<StepMisfit>& misfits,
                                      const std::array<double, kNumChannels>& reference,
                                      const std::vector<std::string>& flight_names, const WhereOptions& o = {});

}  // namespace ste::gap
