// How far a fitted model misses the data, step by step and channel by channel.
//
// The misfit of a step is the sum of its squared whitened residuals at the MAP
// point, per channel: `drag` (Delta C_D / sigma_cd), `altitude`, `speed` and
// `vertical_rate` (each observation against the latent state, in units of its
// sigma). The gap of a flight set is the mean misfit per step; the same number
// on flights simulated from the fitted model is its reference level (what a
// model that describes the data leaves), so gap - reference = 0 means the data
// look like simulated data (see diagnose.h).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "ste/model/ste_model.h"

namespace ste::gap {

enum Channel { kDrag = 0, kAltitude, kSpeed, kVerticalRate, kNumChannels };
inline const char* ChannelName(int c) {
  static const char* const names[] = {"drag", "altitude", "speed", "vertical_rate"};
  return c >= 0 && c < kNumChannels ? names[c] : "?";
}

struct StepMisfit {
  int flight = 0, step = 0;
  std::array<double, kNumChannels> sq{};  // squared whitened residuals per channel
  std::array<double, kNumChannels> r{};   // the whitened residuals themselves (summed where a channel has two)
  double total() const { return sq[0] + sq[1] + sq[2] + sq[3]; }
  // Step features for the breakdown (from the MAP trajectory and the data).
  double altitude_m = 0, tas_mps = 0, accel_mps2 = 0, track_rate_radps = 0, time_fraction = 0;
};

// One entry per interior step (the steps with a drag term) of every flight.
std::vector<StepMisfit> Misfits(const model::SteModel& m, const double* x);

struct GapMeasure {
  double per_step = 0;                           // mean misfit per step
  std::array<double, kNumChannels> channel{};    // its split by channel (sums to per_step)
  std::vector<double> per_flight;                // mean misfit per step of each flight
  int steps = 0;
};
GapMeasure Measure(const std::vector<StepMisfit>& misfits, int n_flights);

// The short-range part of each channel's whitened residuals: half the mean
// squared difference of steps `lag` apart within a flight (the variogram at
// that lag). For noise correlated over fewer than `lag` steps it is the noise
// variance; a smooth misfit (an effect's shape over tens of seconds) barely
// adds to it. The ratio of this number between data and simulated reference
// flights fitted alike measures how much noisier the data are than the
// observation model simulated (see diagnose.h, reference). NaN for a channel
// without such pairs.
std::array<double, kNumChannels> HighFrequencyVariance(const std::vector<StepMisfit>& m, int lag = 1);

// Mean of v and its standard error sd / sqrt(n): NaN mean when v is empty,
// infinite error with fewer than 2 values.
std::pair<double, double> MeanAndStandardError(const std::vector<double>& v);

// Mean misfit per step and its standard error, over blocks of consecutive
// steps of a flight (correlated residuals within a block, roughly independent
// between blocks): 30 steps, fewer for short sets so that there are at least 8
// blocks (not under 5 steps). The error is infinite with fewer than 2 blocks.
std::pair<double, double> BlockMean(const std::vector<StepMisfit>& m);

}  // namespace ste::gap
