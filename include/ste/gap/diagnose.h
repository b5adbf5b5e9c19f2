// The sim-to-real gap diagnosis behind `ste_gap`: measure the gap of a flight
// set under the kinematic STE model, locate it, try each candidate effect,
// score it out of sample and say which effect(s) explain the gap.
//
// Definitions (docs/gap.md):
//  - misfit per step: sum of squared whitened residuals at the MAP (misfit.h);
//  - reference: the same on flights simulated from the fitted model (its C_D0,
//    e and masses, randomised speed schedules, the ADS-B observation model, no
//    effect), fitted with the same model from the values they were simulated
//    with (a local solve), each observation channel scaled to the data's own noise: by the
//    ratio of the short-range variance (3 s) of the data's residuals to the
//    reference flights' (HighFrequencyVariance), so that the reference does
//    not rest on the simulator's noise model;
//  - gap = misfit - reference (per step); 0 means the data look simulated;
//  - a candidate's score: the cross-validated gain in misfit per step over the
//    base model (folds over flights; globals fitted on the training flights and
//    held fixed on the held-out ones, whose per-flight parameters carry a BIC
//    penalty), in units of its standard error; gain and error are the mean
//    and standard error of paired differences over ~30-step blocks of the
//    held-out flights (the pairs share their observation noise);
//  - verdict: effects chosen greedily, each the candidate with the largest gain
//    among those whose gain, held out and in sample, is at least
//    `min_gain_share` of the base misfit, whose in-sample drop of the sum of
//    squared residuals passes the likelihood-ratio bound (chi-square over the
//    added parameters, Bonferroni over the candidates at family-wise level
//    `family_alpha`: is the effect there?) and whose score reaches
//    ScoreThreshold (one-sided `held_out_alpha`, 1.96 at 2.5 %: does its gain
//    carry to withheld flights? An effect that helps only held out compensates
//    for globals fitted without the flight instead of explaining the data);
//    before one is named, the two best that pass are compared on the same
//    withheld blocks (paired.h): if the first does not beat the second by
//    the score threshold, the one adding fewer parameters is named and, when
//    both belong to one confounded family (effects.h), the family is
//    reported rather than a member;
//    ["none"] when no effect passes, unless the reference-polar check
//    (reference_polar.h) names one: an effect that leaves no mark on the
//    residuals but brings a C_D0 outside every published clean value inside.
//
//   gap::GapOptions o;
//   gap::GapReport r = gap::Diagnose(spec, flights, model_options, o);
#pragma once

#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/gap/effects.h"
#include "ste/gap/misfit.h"
#include "ste/gap/note.h"
#include "ste/gap/paired.h"
#include "ste/gap/reference_polar.h"
#include "ste/gap/set_fit.h"
#include "ste/gap/where.h"
#include "ste/gap/wind_check.h"
#include "ste/model/model_options.h"
#include "ste/trajectory/flight.h"
#include "ste/trajectory/preprocess.h"

namespace ste::gap {

struct GapOptions {
  EffectSet candidates = AllEffects();
  int folds = 5;                  // cross-validation folds over flights (at most one per flight)
  int max_lag_steps = 4;          // lag candidates: one stream (LagStream) shifted by -4..4 steps
  // Family-wise false-alarm level of the in-sample likelihood-ratio tests
  // (LikelihoodRatioThreshold) and the one-sided level of each candidate's
  // held-out score (ScoreThreshold).
  double family_alpha = 0.05;
  double held_out_alpha = 0.025;
  double min_score = 0.0;         // > 0: this threshold instead
  double min_gain_share = 0.03;   // gain at least this share of the base misfit per step
  double min_gap_share = 0.05;    // gap at least this share of the reference to call it a gap
  double min_gap_se = 2.5;        // and at least this many standard errors
  int reference_per_flight = 4;   // simulated reference flights per data flight
  int max_effects = 3;            // greedy combination depth
  uint64_t seed = 1;              // reference simulation
  trajectory::PreprocessOptions preprocess;  // for the simulated reference flights
  std::function<void(const std::string&)> progress;  // called between steps (may be empty)
};

struct Candidate {
  std::string effect;              // vocabulary name, or "a+b" for a combination: for people
  EffectSet effects;               // the same, for code: the effect, or a combination's in the order chosen
  double cv_gain = 0;              // cross-validated misfit gain per step (base - effect), penalised
  double cv_gain_se = 0;
  // Misfit per step the full-data fit removes against the model it extends
  // (the base, or the effects chosen before it in a combination).
  double in_sample_gain = 0;
  // Its likelihood-ratio statistic (in-sample gain times the steps: the drop
  // in the sum of squared whitened residuals) and the parameters it adds; the
  // statistic must reach the chi-square bound LikelihoodRatioThreshold.
  double lr_statistic = 0;
  int added_parameters = 0;
  // Misfit per step the base model itself removes when refitted from this
  // candidate's MAP point (its effect parameters dropped): the part of an
  // apparent gain that is the optimiser's, not the effect's. The in-sample
  // gain is measured against the better of the two base fits, so a candidate
  // that changes nothing gains nothing.
  double base_refit_gain = 0;
  double score = 0;                // cv_gain / cv_gain_se (0 when not cross-validated)
  bool cross_validated = false;    // false with one flight (in-sample gain less a BIC penalty)
  double gap_after = 0;            // gap of the full-data fit with the effect
  double cd0_shift = 0, e_shift = 0;
  FitSummary fit;
  std::string note;                // identifiability, prior shifts, why it is not applicable
  std::string prior_shifts;        // the parameters 2 or more prior sd from their prior mean ("" if none)
  bool applicable = true;
  // Why the fit is not a finding: its parameters outside their physical bounds
  // (plausibility.h); "" when plausible. An implausible candidate is never named.
  std::string implausible;
  // Why its value cannot be told from these data even where it improves the
  // fit: a per-flight wind or ISA deviation fitted from ADS-B alone trades
  // against the flight's mass and C_D0 (airspeed or a temperature column would
  // measure it, and then it is no candidate). "" otherwise. A candidate that is
  // not identifiable is never named; where it passes the tests, the report
  // says so (GapReport::unidentified).
  std::string not_identifiable;
};

// The paired held-out comparison of the two best candidates that pass the
// tests, before one is named (paired.h).
struct Separation {
  std::string first, second;  // the named candidate and the runner-up; empty with fewer than two
  PairedGain paired;          // first against second (gain > 0: first predicts the withheld flights better)
  bool separated = true;      // paired score at least ScoreThreshold
  // Not separated and both of one ConfoundedFamily: its name and what would
  // separate its members; empty otherwise.
  std::string family, separated_by;
};

// What a diagnosis's verdict rests on.
enum class VerdictBasis {
  kNone,            // no effect is named
  kMisfit,          // the four tests on the misfit
  kReferencePolar,  // no effect passes them, but one brings a C_D0 outside every published clean value
                    // inside (reference_polar.h)
  kBaseFitFailed,   // the base model's MAP did not converge: nothing was diagnosed
};
// "none", "misfit", "reference polar", "base fit failed": gap.json's verdict.basis.
inline const char* ToString(VerdictBasis b) {
  switch (b) {
    case VerdictBasis::kMisfit: return "misfit";
    case VerdictBasis::kReferencePolar: return "reference polar";
    case VerdictBasis::kBaseFitFailed: return "base fit failed";
    case VerdictBasis::kNone: break;
  }
  return "none";
}

struct GapReport {
  std::string typecode;
  int flights = 0, steps = 0;
  // reference: the simulated reference flights' misfit with each channel
  // scaled by noise_ratio, the data's short-range residual variance over
  // theirs (misfit.h); reference_simulated: unscaled, at the simulator's noise.
  GapMeasure before, after, reference, reference_simulated;
  std::array<double, kNumChannels> noise_ratio{1.0, 1.0, 1.0, 1.0};
  double gap_before = 0, gap_after = 0;   // misfit - reference, per step
  double shrink = 0;                      // 1 - gap_after / gap_before (0 when no gap)
  double gap_se = 0;                      // its standard error (30-step blocks, both sets)
  bool gap_significant = false;
  std::vector<std::string> verdict;       // ranked effect names, or {"none"}: for people and gap.json
  EffectSet chosen;                       // the same for code: the ranked effects, empty for none
  VerdictBasis verdict_basis = VerdictBasis::kNone;
  ReferencePolarCheck reference_polar;
  Separation separation;
  // Candidates that pass the misfit tests but are not identifiable
  // (Candidate::not_identifiable): something of their kind is in the data,
  // and they are not named.
  std::vector<EffectSet> unidentified;
  std::vector<Note> notes;                // what could not be diagnosed and why
  std::vector<WhereEntry> where;
  std::vector<Candidate> candidates;      // single effects: passing ones by gain, then the rest by score
  std::vector<Candidate> combination;     // the greedy steps after the first
  FitSummary base;
  FitSummary after_fit;                   // full-data fit with the verdict's effects (the base fit for "none")
  // Per-step misfits (plots): the data under the base model and with the
  // verdict's effects, and the simulated reference flights.
  std::vector<StepMisfit> steps_before, steps_after, steps_reference;
  double score_threshold = 0, gain_threshold = 0;  // what a candidate had to reach (score; gain per step)
  std::vector<std::string> flight_names;
  // Wind diagnoses checked against measured airspeed, one per flight with TAS;
  // not filled by Diagnose (it needs each flight's groundspeed-only view): see CheckWind.
  std::vector<WindCheck> wind_checks;
  double seconds = 0;
};

// The held-out score a candidate must reach: options.min_score if set, else
// the one-sided normal quantile 1 - held_out_alpha. The family-wise control
// is the likelihood-ratio bound's; this asks that the gain generalise.
double ScoreThreshold(const GapOptions& options);

// The in-sample likelihood-ratio bound: the chi-square quantile with
// `added` degrees of freedom at 1 - family_alpha / candidates (Wilks: with
// the effect absent, fitting `added` more parameters lowers the sum of
// squared whitened residuals by a chi-square(added) amount). 0 for added <= 0.
double LikelihoodRatioThreshold(const GapOptions& options, int candidates, int added);

// @throw std::invalid_argument for no flights or a model other than the
// kinematic one with per-flight masses.
GapReport Diagnose(const aircraft::AircraftSpec& aircraft, const std::vector<trajectory::FlightSeries>& flights,
                   const model::ModelOptions& base, const GapOptions& options);

}  // namespace ste::gap
