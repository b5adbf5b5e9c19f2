// The blind check of the diagnosis (`ste_gap --validate`): flight sets are
// simulated with one effect each (random type, magnitude and seed) or none,
// diagnosed without being told which, and the diagnosed effect is compared
// with the true one: confusion matrix, gap shrink, and the C_D0 bias before
// and after adding the diagnosed effect.
//
// Whether an effect leaves a mark on the residual is measured per set, not
// assumed per effect: the same flights are simulated again without the effect
// (same seed: the same schedules, masses and observation noise) and both sets
// are fitted with the base model. The effect leaves a mark when the base
// model's misfit per step on the effect set exceeds the twin's by the margins
// the diagnosis uses to call a gap (GapOptions::min_gap_se standard errors and
// min_gap_share of the twin's misfit). The measure does not look at the
// diagnosis, so scoring the diagnosis on the marked sets is not circular.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ste/gap/diagnose.h"

namespace ste::gap {

struct ValidateOptions {
  std::vector<std::string> types = {"A320", "B738", "B744", "E190"};
  // Effects simulated (ste_sim's vocabulary; compressibility has no simulator
  // counterpart in a 3,000-10,000 ft climb) plus "none".
  std::vector<std::string> effects = {"none", "wind", "temperature", "derate", "thrust", "bank", "config", "fuelburn",
                                      "lag"};
  int sets_per_effect = 6;  // spread over the types
  int flights_per_set = 5;
  uint64_t seed = 1;
  GapOptions gap;
};

struct ValidationCase {
  std::string type, truth, magnitude;  // true effect ("none") and its simulated magnitude
  std::vector<std::string> verdict;
  EffectSet truth_effects;  // the true effect as the diagnosis names it; empty for none
  EffectSet chosen;         // the diagnosis's verdict (GapReport::chosen); empty for none
  // The top-1 verdict is the true effect (`none` for none).
  bool correct() const { return chosen.empty() ? truth_effects.empty() : EffectSet{chosen.front()} == truth_effects; }
  // It names an effect, and not the true one.
  bool names_another() const { return !chosen.empty() && !correct(); }
  bool gap_significant = false;
  double gap_before = 0, gap_after = 0, shrink = 0;
  // The effect's mark: base-model misfit per step on this set minus that on its
  // effect-free twin, its standard error (paired 30-step blocks), and whether
  // it passes the gap margins; the twin's misfit per step. For "none": zeros, false.
  double mark = 0, mark_se = 0, twin_misfit = 0;
  bool leaves_mark = false;
  double true_cd0 = 0, cd0_before = 0, cd0_after = 0;
  // The single-effect candidates as the diagnosis ranked them (effect, score,
  // held-out gain, in-sample gain), and the thresholds they were held to: the
  // evidence behind the verdict, kept so that it can be read case by case.
  struct Scored {
    std::string effect;
    double score = 0, cv_gain = 0, in_sample_gain = 0, lr_statistic = 0;
    int added_parameters = 0;
  };
  std::vector<Scored> candidates;
  double score_threshold = 0, gain_threshold = 0;
  double seconds = 0;
};

struct ValidationResult {
  std::vector<ValidationCase> cases;
  std::map<std::string, std::map<std::string, int>> confusion;  // truth -> top-1 verdict -> count
  double seconds = 0;
};

ValidationResult RunValidation(const ValidateOptions& o);
std::string ValidationJson(const ValidationResult& r);
// Top-1 correct among the sets whose effect leaves a mark (and among the "none"
// sets, counted as marked), as {correct, total}.
std::pair<int, int> MarkedAccuracy(const ValidationResult& r);
// Median shrink over the sets whose top-1 verdict is their (true, non-none)
// effect and that had a gap to shrink (gap_before > 0; elsewhere the shrink
// is 0 by definition), as {median, sets}; NaN median without such sets.
std::pair<double, int> FoundShrink(const ValidationResult& r);
std::string ValidationMarkdown(const ValidationResult& r);

}  // namespace ste::gap
