// The held-out check of the diagnosis on real flights (`ste_gap --holdout`,
// and `--validate` given inputs): the flights of a type are split into folds;
// on the training flights the diagnosis selects its effects and fits them;
// on each withheld flight the base model and the base model with the selected
// effects are fitted with the training C_D0, e and shared effect parameters
// held fixed (only the withheld flight's own mass, wind or ISA deviation are
// fitted, each with a BIC penalty log(n)/n), and the withheld gap before and
// after is measured against the training reference level.
//
//   gap::HoldoutOptions o;                        // up to 3 folds; leave-one-out below that
//   gap::HoldoutResult h = gap::Holdout(ac, flights, base, o);
//   h.shrink, h.shrink_se, h.gain, h.gain_se      // pooled over the withheld flights
#pragma once

#include <string>
#include <vector>

#include "ste/gap/diagnose.h"
#include "ste/gap/note.h"

namespace ste::gap {

struct HoldoutOptions {
  int folds = 3;  // at most this many folds; leave-one-out when there are no more flights than folds
  GapOptions gap;  // the diagnosis run on each training set
};

struct HoldoutFlight {
  std::string file;
  int fold = 0, steps = 0;
  double misfit_before = 0, misfit_after = 0;  // withheld misfit per step (penalised)
  double gap_before = 0, gap_after = 0;        // minus the training reference level
};

struct HoldoutFold {
  std::vector<std::string> train, test;
  std::vector<std::string> verdict;   // the diagnosis of the training flights
  EffectSet chosen;                   // the same for code (empty: none)
  double cd0 = 0, e = 0;              // training base polar (held fixed on the withheld flights)
  double cd0_after = 0, e_after = 0;  // training polar with the verdict's effects
  double reference = 0;               // training reference misfit per step
  bool cross_validated = false;       // the training diagnosis scored by cross-validation (>= 3 flights)
};

struct HoldoutResult {
  std::string typecode;
  int flights = 0;
  std::vector<HoldoutFold> folds;
  std::vector<HoldoutFlight> withheld;  // every flight once
  // Pooled over the withheld flights (step-weighted): gap before and after,
  // shrink = 1 - max(0, after) / before (0 when before <= 0), its jackknife se
  // over flights; gain = misfit before - after per step, mean and se over flights.
  double gap_before = 0, gap_after = 0, shrink = 0, shrink_se = 0, gain = 0, gain_se = 0;
  std::vector<Note> notes;
  double seconds = 0;
};

// @throw std::invalid_argument for fewer than 2 flights (nothing to withhold)
// or options Diagnose rejects.
HoldoutResult Holdout(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
                      const model::ModelOptions& base, const HoldoutOptions& options);

}  // namespace ste::gap
