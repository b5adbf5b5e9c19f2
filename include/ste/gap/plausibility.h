// Physical bounds of the effects' fitted parameters. A candidate whose fit
// lies outside them is not a finding, whatever it gains: a thrust level of
// 0.5, a wind of 60 m/s at sea level or a day 40 K off ISA is the fit
// absorbing something else (a misfit of another shape, the mass, C_D0), not
// the effect. The bounds are those of transport aircraft in a climb below
// 10,000 ft, wider than the priors' typical ranges and well inside their
// hard bounds, so that a true effect of any real size stays plausible.
//
//   const std::string why = gap::Implausible(candidate.fit);  // "" when plausible
#pragma once

#include <string>
#include <vector>

#include "ste/gap/set_fit.h"

namespace ste::gap {

struct PlausibleRange {
  const char* parameter;  // a key of FitSummary::parameters
  double low, high;
  const char* why;        // what the bounds stand for
};

// One range per reported effect parameter, as each effect states it
// (model::ReportedParameter), in registry order.
const std::vector<PlausibleRange>& PlausibleRanges();

// "" when every parameter of `fit` with a range lies in it (or is absent);
// otherwise what lies outside, e.g. "thrust_level 0.51 outside [0.75, 1.6]
// (the maximum-climb level ...)", several joined by "; ".
std::string Implausible(const FitSummary& fit);

}  // namespace ste::gap
