#include "ste/gap/note.h"

namespace ste::gap {

const char* ToString(NoteCode code) {
  switch (code) {
    case NoteCode::kBaseModel: return "base_model";
    case NoteCode::kNoiseLevelNotMeasured: return "noise_level_not_measured";
    case NoteCode::kFamilyNotSeparated: return "family_not_separated";
    case NoteCode::kRunnerUpNotExcluded: return "runner_up_not_excluded";
    case NoteCode::kBaseFitNotConverged: return "base_fit_not_converged";
    case NoteCode::kNoReferenceFlight: return "no_reference_flight";
    case NoteCode::kReferenceFlightsMissing: return "reference_flights_missing";
    case NoteCode::kPassesButNotIdentifiable: return "passes_but_not_identifiable";
    case NoteCode::kReferencePolar: return "reference_polar";
    case NoteCode::kTooFewSteps: return "too_few_steps";
    case NoteCode::kGapWithinNoise: return "gap_within_noise";
    case NoteCode::kInSampleScoring: return "in_sample_scoring";
    case NoteCode::kMovesAgainstPrior: return "moves_against_prior";
    case NoteCode::kSelectionUnstable: return "selection_unstable";
    case NoteCode::kNothingSelected: return "nothing_selected";
    case NoteCode::kInSampleTraining: return "in_sample_training";
    case NoteCode::kNoWithheldGap: return "no_withheld_gap";
  }
  return "unknown";
}

}  // namespace ste::gap
