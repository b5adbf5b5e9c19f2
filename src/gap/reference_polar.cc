#include "ste/gap/reference_polar.h"

#include "ste/gap/effects.h"
#include "ste/gap/plausibility.h"

#include <algorithm>
#include <cmath>

#include "internal/text.h"

namespace ste::gap {
namespace {

// Distance from the published median on the log scale (C_D0 is positive and its
// published values are skewed towards high ones).
double LogDistance(double cd0) { return std::fabs(std::log(cd0 / kPublishedCleanCd0Median)); }

std::string Fmt(double v, int digits = 4) { return internal::Fixed(v, digits); }

std::string Name(Effect e) { return ToString(e); }

// A relative mass change the note calls a move of the masses rather than noise
// of the refit (1 %: the masses' Laplace sd on one climb is 2-5 %).
constexpr double kMassShiftWorthNaming = 0.01;

void NoteMassAbsorption(const FitSummary& base, const FitSummary& base_with_reference, ReferencePolarCheck* r) {
  if (!(base.mean_mass_kg > 0) || !(base_with_reference.mean_mass_kg > 0)) return;
  if (OutsidePublishedCleanSpan(base_with_reference.cd0)) return;
  const double shift = base_with_reference.mean_mass_kg / base.mean_mass_kg - 1;
  // The polar moves in the direction a thrust level would move it only if the
  // masses move the way that thrust level would: lower C_D0 with more thrust
  // or less mass, so a C_D0 raised into the span takes the mass down.
  const bool raised = base_with_reference.cd0 > base.cd0;
  if (std::fabs(shift) < kMassShiftWorthNaming || (shift < 0) != raised) return;
  r->mass_shift = shift;
  r->family = model::kThrustAndMassFamily.name;
  r->separated_by = model::kThrustAndMassFamily.separated_by;
  r->note += "; the base model itself reaches C_D0 " + Fmt(base_with_reference.cd0) +
             " under that prior by moving the masses " + (shift < 0 ? "down " : "up ") +
             internal::Fixed(100 * std::fabs(shift), 1) + " % (cost +" +
             internal::Fixed(base_with_reference.cost - base.cost, 2) +
             "): in these data the thrust level and the masses trade (the '" + r->family +
             "' family), so the polar is not identified against the mass; " + r->separated_by +
             " would separate them";
}

}  // namespace

bool OutsidePublishedCleanSpan(double cd0) {
  return cd0 > 0 && (cd0 < kPublishedCleanCd0Low || cd0 > kPublishedCleanCd0High);
}

model::ModelOptions WithPublishedCd0Prior(model::ModelOptions options) {
  options.cd0_prior_mean = kPublishedCleanCd0Mean;
  options.cd0_prior_sd = kPublishedCleanCd0Sd;
  return options;
}

ReferencePolarCheck CheckReferencePolar(const FitSummary& base, const FitSummary& base_with_reference,
                                        const std::vector<ReferenceCandidate>& candidates) {
  ReferencePolarCheck r;
  r.base_cd0 = base.cd0;
  const std::string span = "[" + Fmt(kPublishedCleanCd0Low, 3) + ", " + Fmt(kPublishedCleanCd0High, 3) + "]";
  if (!OutsidePublishedCleanSpan(base.cd0)) {
    r.note = "C_D0 " + Fmt(base.cd0) + " is within the published clean span " + span;
    return r;
  }
  r.applied = true;
  const std::string where = base.cd0 < kPublishedCleanCd0Low ? "below" : "above";
  r.note = "C_D0 " + Fmt(base.cd0) + " lies " + where + " the published clean span " + span;
  if (!base_with_reference.converged) {
    r.note += "; the base fit with the published prior on C_D0 did not converge: no attribution";
    return r;
  }
  r.base_cd0_with_reference = base_with_reference.cd0;
  std::vector<std::pair<const ReferenceCandidate*, double>> qualified;  // with their savings
  for (const ReferenceCandidate& c : candidates) {
    if (!c.fit.converged || !c.fit_with_reference.converged || !(c.fit_with_reference.cd0 > 0)) continue;
    const double gain = base_with_reference.cost - c.fit_with_reference.cost;
    r.posterior_gains.emplace_back(Name(c.effect), gain);
    if (!Implausible(c.fit_with_reference).empty()) continue;  // an implausible fit is no attribution
    // The attribution names the effect that lets the polar be an ordinary one: a
    // candidate whose C_D0 stays outside the published span under the published
    // prior explains the cost of something else, not the polar.
    if (OutsidePublishedCleanSpan(c.fit_with_reference.cd0)) continue;
    if (gain >= c.min_gain && gain > 0) qualified.emplace_back(&c, gain);
  }
  std::stable_sort(qualified.begin(), qualified.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  const ReferenceCandidate* best = qualified.empty() ? nullptr : qualified[0].first;
  double best_gain = qualified.empty() ? 0.0 : qualified[0].second;
  std::string separation;
  if (qualified.size() >= 2) {
    auto [second, second_gain] = qualified[1];
    r.runner_up = Name(second->effect);
    r.separated = best_gain - second_gain >= std::min(best->min_gain, second->min_gain);
    if (!r.separated) {
      // The data do not ask for the richer of the two: name the one adding fewer parameters.
      if (second->added_parameters < best->added_parameters) {
        std::swap(best, second);
        std::swap(best_gain, second_gain);
        r.runner_up = Name(second->effect);
      }
      const ConfoundedFamily* family = FamilyOf(best->effect);
      if (family && family == FamilyOf(second->effect)) {
        r.family = family->name;
        r.separated_by = family->separated_by;
      }
      separation = "; " + Name(second->effect) + " saves about as much (" + Fmt(second_gain, 2) + "): " +
                   (r.family.empty() ? Name(best->effect) + " is named as the one with fewer parameters, " + Name(second->effect) +
                                           " is not excluded"
                                     : "an effect of the '" + r.family + "' family lets the polar be an ordinary one, "
                                       "these data do not say which (" + Name(best->effect) + " is named as the one with "
                                       "fewer parameters); " + r.separated_by + " would separate them");
    }
  }
  const std::string prior = "Normal(" + Fmt(kPublishedCleanCd0Mean) + ", " + Fmt(kPublishedCleanCd0Sd) + ")";
  if (!best) {
    r.note += "; no candidate brings C_D0 inside that span and saves enough under the published prior on C_D0, " +
              prior + " (half the likelihood-ratio bound of its added parameters)";
    NoteMassAbsorption(base, base_with_reference, &r);
    return r;
  }
  r.candidate = Name(best->effect);
  r.candidate_effects = {best->effect};
  r.candidate_cd0 = best->fit.cd0;
  r.candidate_cd0_with_reference = best->fit_with_reference.cd0;
  r.posterior_gain = best_gain;
  const double before = LogDistance(base_with_reference.cd0);
  r.shrink = before > 0 ? 1.0 - LogDistance(best->fit_with_reference.cd0) / before : 0.0;
  r.note += "; under the published prior on C_D0, " + prior + ", " + Name(best->effect) + " saves the most (" +
            Fmt(best_gain, 2) + " in -log posterior; C_D0 " + Fmt(base_with_reference.cd0) + " -> " +
            Fmt(best->fit_with_reference.cd0) + "): named on the reference polar, not on the residuals" + separation;
  return r;
}

}  // namespace ste::gap
