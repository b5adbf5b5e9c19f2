// Physical bounds of the effects' fitted parameters; see include/ste/gap/plausibility.h.
#include "ste/gap/plausibility.h"

#include <cmath>
#include <cstdio>
#include <tuple>

#include "ste/gap/effects.h"

namespace ste::gap {

const std::vector<PlausibleRange>& PlausibleRanges() {
  static const std::vector<PlausibleRange> ranges = [] {
    std::vector<PlausibleRange> v;
    for (Effect e : AllEffects())
      for (const model::ReportedParameter& p : e->reported())
        v.push_back({p.name, p.plausible_low, p.plausible_high, p.plausible_why});
    return v;
  }();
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
