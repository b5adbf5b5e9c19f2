// Physical bounds of the effects' fitted parameters; see include/ste/gap/plausibility.h.
#include "ste/gap/plausibility.h"

#include <cmath>
#include <cstdio>
#include <tuple>

namespace ste::gap {

const std::vector<PlausibleRange>& PlausibleRanges() {
  static const std::vector<PlausibleRange> ranges = {
      // A derated climb: operators derate by up to about 25 % (climb 1 and 2); 40 % is beyond any.
      {"thrust_factor", 0.6, 1.05, "a climb derate of at most 40 %"},
      // Real climbs need 1.1-1.5 times the maximum-climb model (recorder flights); below 0.75 the
      // engine could not fly the climb it is fitted to.
      {"thrust_level", 0.75, 1.6, "the maximum-climb level measured on recorder flights, 1.1-1.5, with margin"},
      // Full landing flaps add about 0.08 (the paper's increments); more is not a flap setting.
      {"flap_dcd0", 0.0, 0.1, "at most the landing-flap increment, 0.08, with margin"},
      // The fuel model is a factor on the engine's fuel flow: a fifth to three times it.
      {"fuel_factor", 0.2, 3.0, "a fifth to three times the engine's fuel model"},
      // Transonic drag rise of airliner wings starts between Mach 0.6 and 0.9.
      {"critical_mach", 0.6, 0.9, "the drag-divergence Mach of airliner wings"},
      // ISA deviations of the lower troposphere stay within about 35 K (polar winter, desert summer).
      {"dT_K", -35.0, 35.0, "temperature deviations from ISA observed below 10,000 ft"},
      // Surface winds above 30 m/s (58 kt) stop departures; 50 m/s (97 kt) at 10,000 ft is a jet-stream day.
      {"wind_sea_level_mps", -30.0, 30.0, "the strongest surface winds airliners depart in"},
      {"wind_10000ft_mps", -50.0, 50.0, "the strongest winds at 10,000 ft"},
      // Position and velocity messages are each broadcast twice a second; an offset between
      // the streams of a feed or a receiver is seconds (0.3-4 s on the real sets). A stream
      // held back by more than 15 s is a reception gap, not a lag.
      {"lag_s", -15.0, 15.0, "an offset between the ADS-B position and velocity streams"},
  };
  return ranges;
}

std::string Implausible(const FitSummary& fit) {
  std::string out;
  char buf[256];
  for (const PlausibleRange& r : PlausibleRanges()) {
    // Per-flight parameters by their extremes over the flights (a mean of +60 and -60 m/s is not 0).
    double lo, hi;
    if (const auto range = fit.parameter_range.find(r.parameter); range != fit.parameter_range.end()) {
      std::tie(lo, hi) = range->second;
    } else if (const auto it = fit.parameters.find(r.parameter); it != fit.parameters.end()) {
      lo = hi = it->second;
    } else {
      continue;
    }
    if (std::isfinite(lo) && std::isfinite(hi) && lo >= r.low && hi <= r.high) continue;
    if (lo == hi)
      std::snprintf(buf, sizeof buf, "%s %.3g outside [%g, %g] (%s)", r.parameter, lo, r.low, r.high, r.why);
    else
      std::snprintf(buf, sizeof buf, "%s from %.3g to %.3g over the flights, outside [%g, %g] (%s)", r.parameter, lo,
                    hi, r.low, r.high, r.why);
    out += (out.empty() ? "" : "; ") + std::string(buf);
  }
  return out;
}

}  // namespace ste::gap
