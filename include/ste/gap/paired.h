// Paired comparison of two models' held-out misfits over the same withheld
// steps: the held-out score of a candidate against the base model, and the
// test between the two best candidates before one of them is named.
//
// Each withheld flight is cut into blocks of about 30 steps by time fraction,
// so that two effect sets' blocks of a flight cover the same part of its climb
// (a lag shift trims a few steps). The pairs share their observation noise,
// which cancels in the difference; the blocks are roughly independent of each
// other, so the standard error is the spread of the block differences.
//
//   gap::PairedGain g = gap::ComparePaired(base_held_out, candidate_held_out);
//   g.score;  // > 0: the candidate predicts the withheld flights better
#pragma once

#include <vector>

namespace ste::gap {

// Held-out misfits of one effect set: per flight (penalised for its per-flight
// parameters) and per block of each flight.
struct HeldOutMisfit {
  std::vector<double> per_flight;
  std::vector<std::vector<double>> blocks;
};

struct PairedGain {
  double gain = 0;        // mean over the pairs of (a - b): what b removes against a [per step]
  double se = 0;          // its standard error (infinite with fewer than 2 pairs)
  double score = 0;       // gain / se; 0 without pairs
  int pairs = 0;
};

// b against a, over the blocks both have (finite in both).
PairedGain ComparePaired(const HeldOutMisfit& a, const HeldOutMisfit& b);

}  // namespace ste::gap
