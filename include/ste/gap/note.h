// What the diagnosis could not do, or qualifies, as typed notes: a code that
// programs and tests compare, the message users read, and the candidate or
// quantity it concerns. Written to gap.json as {"code", "message", "subject"}.
#pragma once

#include <string>
#include <vector>

#include "ste/fit/finding.h"

namespace ste::gap {

enum class NoteCode {
  kBaseModel,                 // how the base model's thrust level was set
  kNoiseLevelNotMeasured,     // the update interval hides the data's own noise level
  kFamilyNotSeparated,        // an effect of a confounded family is there, not which one
  kRunnerUpNotExcluded,       // the second best candidate is not excluded
  kBaseFitNotConverged,       // no diagnosis: the base fit did not converge
  kNoReferenceFlight,         // no reference flight could be simulated
  kReferenceFlightsMissing,   // some reference flights could not be simulated
  kPassesButNotIdentifiable,  // passes the misfit tests, not identifiable from these data
  kReferencePolar,            // the check against the published polars
  kTooFewSteps,               // too few steps to measure the noise of the gap
  kGapWithinNoise,            // the gap is within its noise (with the qualifier of the message)
  kInSampleScoring,           // fewer than 3 flights: scored in sample with a BIC penalty
  kMovesAgainstPrior,         // no mark, but its parameter moves against its prior
  // The holdout check.
  kSelectionUnstable,         // the training sets disagree on the verdict
  kNothingSelected,           // no effect selected on any training set
  kInSampleTraining,          // training sets of fewer than 3 flights
  kNoWithheldGap,             // no gap on the withheld flights: shrink not defined
};

// The code's stable snake_case name, as written to gap.json.
const char* ToString(NoteCode code);

struct Note {
  NoteCode code;
  std::string message;
  std::string subject = "";  // the candidate ("wind+lag") or quantity it concerns; "" the diagnosis
};

using fit::Contains;  // Contains(notes, NoteCode::k...)

}  // namespace ste::gap
