// What a fit found that its user must know: a code that code decides on, how
// grave it is, what it concerns and its numbers, and a message for people.
// summary.json lists each as {code, severity, subject, values, message} in
// `findings`; `warnings` keeps the messages alone (docs/outputs.md).
//
//   if (fit::Contains(map.warnings, fit::FindingCode::kEOnPriorBound)) ...
#pragma once

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace ste::fit {

enum class FindingCode {
  // The MAP fit (FitMap).
  kStartNotEvaluable,      // the model cannot be evaluated at its starting point
  kSigmaCdAtFloor,         // a profiled sigma_cd ended on its floor
  kNoUsableSolution,       // the solver returned no usable point
  kSolverNotConverged,     // it stopped before convergence
  kCostAbsurd,             // the final cost is not finite, or absurd for the residuals
  kLastPointNotEvaluable,  // the model cannot be evaluated at the last point
  kEOnPriorBound,          // the MAP of e on a bound of its prior
  kLaplaceFailed,          // no Laplace covariance
  // The fit of a type (fit::MapWarnings).
  kLowCd0UncalibratedThrust,  // C_D0 below the published range with an uncalibrated thrust level
  kHighClimbUnmodelled,       // a climb above 10,000 ft: its thrust level and wave drag are not modelled
  kSampledLevelWithDescents,  // the climb's thrust level sampled beside idle descents: it drifts up with the masses
  // The posterior (SamplePosterior).
  kRhatHigh,            // R-hat above 1.01
  kRhatUnavailable,     // constant or non-finite draws
  kEssBulkLow,          // bulk ESS below 400
  kEssTailLow,          // tail ESS below 400
  kEbfmiLow,            // E-BFMI below 0.3 in a chain
  kChainFailed,         // a chain stopped on an error
  kDivergences,         // divergent transitions after warm-up
  kMaxTreeDepth,        // transitions at the maximum tree depth
  kEPiledAtBound,       // draws of e piled against a bound of its prior
  kCd0PiledAtZero,      // draws of C_D0 piled against 0
  kMassPiledAtBound,    // draws of a flight's mass piled against OEW or MTOW
  kInterrupted,         // sampling stopped by a signal: chains cut to a common length
};

// The code's stable snake_case name, as written to summary.json: "e_on_prior_bound".
const char* ToString(FindingCode code);

// kError: the result is not a fit of the data (no usable point, a failed
// chain); kWarning: a result to use with care (unconverged, low ESS,
// divergences, an estimate against a bound); kNote: what the data do not
// say, with the result still sound (e on its prior bound, a tree-depth limit).
enum class Severity { kNote, kWarning, kError };
const char* ToString(Severity s);  // "note", "warning", "error"
// Each code's severity, fixed by the code.
Severity SeverityOf(FindingCode code);

struct Finding {
  FindingCode code;
  std::string message;
  std::string subject = "";               // the quantity or flight it concerns ("e", "mass_flight.3"); "" the fit
  std::map<std::string, double> values = {};  // its numbers ("rhat": 1.03, "share": 0.2)
  Severity severity() const { return SeverityOf(code); }
};

// Whether any of `items` has `code`: findings here, and every other list of
// coded entries (gap::Note) through the same template.
template <class Coded>
bool Contains(const std::vector<Coded>& items, decltype(Coded::code) code) {
  return std::any_of(items.begin(), items.end(), [code](const Coded& item) { return item.code == code; });
}
// The messages, in order.
std::vector<std::string> Messages(const std::vector<Finding>& findings);

}  // namespace ste::fit
