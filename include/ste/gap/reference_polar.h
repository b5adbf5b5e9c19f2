// The published clean polars as outside knowledge for the gap diagnosis.
//
// Some effects leave no mark on the residuals: a thrust level off by 25 % is
// absorbed by C_D0 and the masses at almost no cost in misfit (docs/gap.md,
// docs/model.md "Thrust level"), so the misfit tests cannot name them. What
// still shows is the polar: a clean C_D0 outside the span of every published
// one. That is the detection. The attribution refits the base model and each
// candidate with the published values as a prior on C_D0 and names the
// candidate whose posterior gains most: the effect that lets the polar be an
// ordinary one at the least cost in fit and in its own prior. (A candidate's
// own fit keeps C_D0 low: its parameter trades against C_D0 at no cost in fit,
// and its prior holds it near the base model; only outside knowledge moves it.)
//
//   gap::ReferencePolarCheck r = gap::CheckReferencePolar(base_fit, base_fit_ref, candidate_fits);
//   if (!r.candidate.empty()) ...  // named on the reference polar, not on the residuals
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "ste/aircraft/published_polars.h"
#include "ste/gap/effects.h"
#include "ste/gap/set_fit.h"
#include "ste/model/model_options.h"

namespace ste::gap {

using aircraft::kPublishedCleanCd0High;
using aircraft::kPublishedCleanCd0Low;
using aircraft::kPublishedCleanCd0Mean;
using aircraft::kPublishedCleanCd0Median;
using aircraft::kPublishedCleanCd0Sd;

// `options` with the published values as the prior of C_D0, Normal(mean, sd).
model::ModelOptions WithPublishedCd0Prior(model::ModelOptions options);

// A candidate for the attribution: its fit without the published prior (the
// diagnosis's own) and with it, and the saving it must reach: half the
// likelihood-ratio bound of the misfit tests for its added parameters (at least
// one), since twice the saving in -log posterior plays the likelihood ratio's part.
struct ReferenceCandidate {
  Effect effect;
  FitSummary fit, fit_with_reference;
  double min_gain = 0;
  int added_parameters = 1;
};

struct ReferencePolarCheck {
  bool applied = false;     // the base fit's C_D0 lies outside the published span
  double base_cd0 = NAN;
  double base_cd0_with_reference = NAN;  // the base fit's C_D0 with the published prior
  std::string candidate;    // the candidate named on the reference polar ("" if none qualifies)
  EffectSet candidate_effects;  // the same, for code (empty if none qualifies)
  double candidate_cd0 = NAN;                 // its C_D0, fitted without the published prior
  double candidate_cd0_with_reference = NAN;  // and with it
  // Cost (negative log posterior) each candidate saves under the published
  // prior, against the base model under it, in candidate order.
  std::vector<std::pair<std::string, double>> posterior_gains;
  double posterior_gain = NAN;  // the named candidate's
  // The runner-up among the candidates that qualify, and whether the named one
  // saves more than it by at least the smaller of their min_gain. When not,
  // the one adding fewer parameters is named and, if both belong to one
  // confounded family (effects.h), the family and what would separate them.
  std::string runner_up;
  bool separated = true;
  std::string family, separated_by;
  // When no candidate qualifies but the base model itself reaches the span
  // under the published prior by moving the masses: their relative change
  // (mean fitted mass with the prior / without - 1), and family and
  // separated_by name the thrust-and-mass family. NaN otherwise.
  double mass_shift = NAN;
  // 1 - |log(C_D0 cand / median)| / |log(C_D0 base / median)|, both with the
  // published prior: how much nearer the published median the candidate lets
  // the polar sit (0 when not applied).
  double shrink = 0;
  std::string note;         // what was checked and why a candidate was or was not named
};

// base: the base model's fit; base_with_reference: the same with the published
// prior on C_D0. Candidates qualify when both their fits converged, their C_D0
// under the published prior lies inside the published clean span, and they
// save at least their min_gain under that prior; the largest saving is named,
// unless the runner-up is not separated from it (ReferencePolarCheck::separated).
ReferencePolarCheck CheckReferencePolar(const FitSummary& base, const FitSummary& base_with_reference,
                                        const std::vector<ReferenceCandidate>& candidates);

// Whether the base fit's C_D0 calls for the check.
bool OutsidePublishedCleanSpan(double cd0);

}  // namespace ste::gap
