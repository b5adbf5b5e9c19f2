// What each phase of whole flights contributes: the type's MAP fit on the
// series of each requested phase alone, beside the joint fit of all of them,
// with the prior-to-Laplace contraction of C_D0, e and the thrust levels, and the agreement of
// the single-phase polars (docs/model.md, "Whole flights").
//
//   std::vector<fit::PhaseSetFit> sets = fit::FitPhaseSets(tf, req);   // after FitType
//   fit::PhaseAgreement a = fit::ComparePhases(sets);
#pragma once

#include <string>
#include <vector>

#include "ste/fit/map_fit.h"
#include "ste/model/ste_model.h"
#include "ste/trajectory/flight.h"

namespace ste::fit {

struct TypeFit;
struct FitRequest;

struct PhaseSetFit {
  std::vector<trajectory::FlightPhase> phases;  // one phase, or all of the joint fit
  int series = 0, steps = 0;
  bool converged = false;
  double cd0 = NAN, cd0_sd = NAN, e = NAN, e_sd = NAN;
  bool e_on_prior_bound = false;
  // 1 - (Laplace sd / prior sd)^2: how much the data narrowed the prior.
  double cd0_contraction = NAN, e_contraction = NAN;
  double thrust_factor = NAN, idle_thrust_level = NAN;
  // A sampled level's Laplace sd and its contraction on the log scale,
  // 1 - (sd / value / prior log sd)^2; NaN when the level is held, or when the
  // set has no series it enters (the climb's level in descents alone, the
  // idle level without a descent). With a recorded mass a climb fixes its
  // level; without, it trades against the mass and the contraction says so.
  double thrust_factor_sd = NAN, thrust_factor_contraction = NAN;
  double idle_thrust_level_sd = NAN, idle_thrust_level_contraction = NAN;
  double mean_mass_kg = NAN;  // the series' fitted masses, averaged
  // false for descents alone without a recorded mass. An idle descent
  // measures the lift-to-drag ratio, D / L = C_D0 / C_L + k C_L, and C_L
  // scales with the mass: a mass s times larger, with C_D0 and e s times
  // larger, scales every step's Delta C_D by s and changes nothing else (only
  // the small idle thrust breaks the tie). Along that ridge the mass is set
  // by the priors and by how the model's sigma_cd compares with the data's
  // misfit, not by the physics; its C_D0 moves with it.
  bool mass_identified = true;
  std::string note;           // why a set has no numbers, or what they do not say
};

// The single-phase fits of a whole-flight type (its model's series grouped by
// phase, each group fitted alone with the type's options and thrust level),
// then the joint fit itself (tf.map). Empty unless the model holds series of
// more than one phase.
std::vector<PhaseSetFit> FitPhaseSets(const TypeFit& tf, const FitRequest& req);

// Whether the single-phase polars agree: for the two single-phase fits with
// the smallest sd of C_D0 whose masses are identified (mass_identified), z =
// difference / sqrt(sd_1^2 + sd_2^2) of C_D0 and of e. |z| > 2 says one
// phase's model does not hold on these flights.
struct PhaseAgreement {
  bool available = false;
  std::string first, second;  // the phases compared
  double cd0_z = NAN, e_z = NAN;
  bool agree = true;
  std::string note;
};
PhaseAgreement ComparePhases(const std::vector<PhaseSetFit>& sets);

}  // namespace ste::fit
