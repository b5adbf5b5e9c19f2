#include "ste/gap/holdout.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "ste/gap/set_fit.h"

namespace ste::gap {
namespace {

// C_D0, e and the effect parameters of a training fit, as FitStart::globals
// (which holds the shared ones fixed and ignores the per-flight means).
std::map<std::string, double> Globals(const FitSummary& f) {
  std::map<std::string, double> g(f.parameters.begin(), f.parameters.end());
  g["cd0"] = f.cd0;
  g["e"] = f.e;
  return g;
}

// Withheld misfit per step of each flight (penalised) under `s` with the globals fixed.
std::vector<double> Withheld(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& test,
                             const model::ModelOptions& base, const EffectSet& s, const FitSummary& training) {
  FitStart st;
  st.fix_globals = true;
  st.globals = Globals(training);
  st.cd0 = training.cd0;
  st.e = training.e;
  const SetFit f = FitSet(ac, test, WithFormOf(WithEffects(base, s), training), HasDataShift(s) ? training.lag : StreamShift{}, st, false);
  std::vector<double> out;
  for (size_t j = 0; j < test.size(); ++j) out.push_back(PenalisedMisfit(f.summary.misfit.per_flight[j], s, test[j]));
  return out;
}

struct Pooled {
  double before = 0, after = 0, shrink = 0;
};

Pooled Pool(const std::vector<HoldoutFlight>& w, int skip) {
  double nb = 0, sb = 0, sa = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    if (static_cast<int>(i) == skip) continue;
    nb += w[i].steps;
    sb += w[i].steps * w[i].gap_before;
    sa += w[i].steps * w[i].gap_after;
  }
  Pooled p;
  if (nb <= 0) return p;
  p.before = sb / nb;
  p.after = sa / nb;
  p.shrink = p.before > 0 ? 1.0 - std::max(0.0, p.after) / p.before : 0.0;
  return p;
}

}  // namespace

HoldoutResult Holdout(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
                      const model::ModelOptions& base, const HoldoutOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(flights.size());
  if (n < 2) throw std::invalid_argument("Holdout: " + std::to_string(n) + " flight(s): at least 2 are needed to withhold one");
  if (o.folds < 2) throw std::invalid_argument("Holdout: at least 2 folds");
  HoldoutResult res;
  res.typecode = ac.typecode;
  res.flights = n;
  const int k = std::min(o.folds, n);
  for (int fold = 0; fold < k; ++fold) {
    std::vector<trajectory::FlightSeries> train, test;
    HoldoutFold hf;
    for (int i = 0; i < n; ++i) {
      (i % k == fold ? test : train).push_back(flights[i]);
      (i % k == fold ? hf.test : hf.train).push_back(flights[i].file);
    }
    GapOptions go = o.gap;
    if (o.gap.progress) {
      const std::string prefix = "held-out fold " + std::to_string(fold + 1) + "/" + std::to_string(k) + ": ";
      go.progress = [prefix, p = o.gap.progress](const std::string& s) { p(prefix + s); };
    }
    const GapReport r = Diagnose(ac, train, base, go);
    hf.verdict = r.verdict;
    hf.chosen = r.chosen;
    hf.cd0 = r.base.cd0;
    hf.e = r.base.e;
    hf.cd0_after = r.after_fit.cd0;
    hf.e_after = r.after_fit.e;
    hf.reference = r.reference.per_step;
    hf.cross_validated = train.size() >= 3;
    const EffectSet& chosen = r.chosen;
    const std::vector<double> before = Withheld(ac, test, base, {}, r.base);
    const std::vector<double> after = chosen.empty() ? before : Withheld(ac, test, base, chosen, r.after_fit);
    for (size_t j = 0; j < test.size(); ++j) {
      HoldoutFlight w;
      w.file = test[j].file;
      w.fold = fold;
      w.steps = std::max(1, static_cast<int>(test[j].size()) - 2);
      w.misfit_before = before[j];
      w.misfit_after = after[j];
      w.gap_before = before[j] - hf.reference;
      w.gap_after = after[j] - hf.reference;
      res.withheld.push_back(w);
    }
    res.folds.push_back(hf);
  }
  const Pooled all = Pool(res.withheld, -1);
  res.gap_before = all.before;
  res.gap_after = all.after;
  res.shrink = all.shrink;
  // Jackknife over withheld flights.
  const int m = static_cast<int>(res.withheld.size());
  if (m >= 2) {
    std::vector<double> jk;
    for (int i = 0; i < m; ++i) jk.push_back(Pool(res.withheld, i).shrink);
    const double mean = std::accumulate(jk.begin(), jk.end(), 0.0) / m;
    double ss = 0;
    for (double v : jk) ss += (v - mean) * (v - mean);
    res.shrink_se = std::sqrt((m - 1.0) / m * ss);
  }
  std::vector<double> gains;
  for (const HoldoutFlight& w : res.withheld) gains.push_back(w.misfit_before - w.misfit_after);
  res.gain = std::accumulate(gains.begin(), gains.end(), 0.0) / m;
  if (m >= 2) {
    double ss = 0;
    for (double g : gains) ss += (g - res.gain) * (g - res.gain);
    res.gain_se = std::sqrt(ss / (m - 1) / m);
  }
  bool any_none = false, all_same = true;
  for (const HoldoutFold& f : res.folds) {
    any_none = any_none || f.chosen.empty();
    all_same = all_same && f.chosen == res.folds.front().chosen;
  }
  if (!all_same)
    res.notes.push_back({NoteCode::kSelectionUnstable, "the training sets disagree on the verdict: the selection is not stable"});
  if (any_none && all_same)
    res.notes.push_back({NoteCode::kNothingSelected,
                         "no effect selected on any training set: nothing to carry to the withheld flights (shrink 0)"});
  if (std::any_of(res.folds.begin(), res.folds.end(), [](const HoldoutFold& f) { return !f.cross_validated; }))
    res.notes.push_back({NoteCode::kInSampleTraining,
                         "training sets of fewer than 3 flights: their effects were selected in sample (BIC penalty)"});
  if (!(res.gap_before > 0))
    res.notes.push_back({NoteCode::kNoWithheldGap,
                         "no gap on the withheld flights against the training reference: shrink not defined (0)"});
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace ste::gap
