#include "ste/gap/diagnose.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <atomic>
#include <exception>
#include <mutex>
#include <memory>
#include <random>
#include <stdexcept>

#include "ste/diagnostics/diagnostics.h"
#include "ste/fit/map_fit.h"
#include "ste/gap/paired.h"
#include "ste/gap/plausibility.h"
#include "ste/model/effect_residuals.h"
#include "ste/model/ste_model.h"
#include "ste/sim/simulator.h"
#include "ste/units.h"
#include "internal/threads.h"

namespace ste::gap {
namespace {

// Cross-validation over flights needs at least this many (a standard error from
// two held-out gains means nothing); fewer are scored in sample.
constexpr size_t kMinCrossValidationFlights = 3;

// The lag of the noise level's variogram (HighFrequencyVariance): about 3 s,
// so that noise correlated over a second or two (a value repeated until the
// next message, a smoothed stream) counts in full in data and reference
// alike, and far below the tens of seconds over which an effect changes the
// residuals. On an effect-free set of the independent simulator the twin's
// scaled gap is 0.19 below the data at 1 s (stale altitudes there decorrelate
// within a step, not in ste_sim) and 0.05 at 3 s. Data on a coarser grid
// than kNoiseLagMaxDt_s cannot separate noise from misfit this way and keep
// the simulated reference.
constexpr double kNoiseLag_s = 3.0;
constexpr double kNoiseLagMaxDt_s = 3.0;
// Scaled: the observation channels, whose noise is the ADS-B data's. The
// drag channel's sigma is the model's, not an observation's, and the energy
// balance is where the effects show: it keeps the simulated reference.
constexpr bool kScaledChannel[kNumChannels] = {false, true, true, true};
static_assert(kDrag == 0, "kScaledChannel is in Channel order");

// Threads for the independent fits of the candidates and of each greedy step.
constexpr int kWorkers = 2;

// One or two flights are scored in sample, not cross-validated: a candidate
// must then gain this many times the share a cross-validated one must.
constexpr double kInSampleGainFactor = 3.0;
// A gain below this share of the base misfit per step is no mark on the
// residuals (and a base refit that removes more is worth a note).
constexpr double kNegligibleGainShare = 0.01;
// A held-out score below this is no mark; a parameter this many prior sd from
// its prior mean is reported as moving against its prior.
constexpr double kNoMarkScore = 2.0;
constexpr double kPriorShiftSd = 2.0;
// The reference flights: the fitted C_D0 with a floor (a C_D0 piled at 0 flies
// no climb that resembles the data), the fitted masses kept above OEW, and a
// climb from 1,000 ft below the window (at most 1,500 ft) to 1,500 ft above it.
constexpr double kMinReferenceCd0 = 0.005;
constexpr double kMinReferenceMassOverOew = 1.02;
constexpr double kReferenceStartBelowWindow_ft = 1000.0, kReferenceMaxStart_ft = 1500.0;
constexpr double kReferenceEndAboveWindow_ft = 1500.0;
// A candidate on the reference polar must save this share of the
// likelihood-ratio bound of its added parameters under the published prior.
constexpr double kReferencePolarGainShare = 0.5;

// Blocks per flight: one per 30 steps, at least one.
int BlocksOf(const trajectory::FlightSeries& f) { return std::max(1, static_cast<int>(f.size()) / 30); }

struct Scored {
  double gain = 0, se = 0, score = 0;
  bool cross_validated = false;
  HeldOutMisfit held;  // of the set scored (cross-validated only)
};

// A candidate's notes, one clause after another.
void AddNote(Candidate* c, const std::string& text) { c->note += (c->note.empty() ? "" : "; ") + text; }

// A fit outside the physical bounds of its effect is not a finding (plausibility.h).
void MarkImplausible(Candidate* c) {
  c->implausible = Implausible(c->fit);
  if (!c->implausible.empty()) AddNote(c, "not a finding, implausible: " + c->implausible);
}

class Diagnoser {
 public:
  Diagnoser(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
            const model::ModelOptions& base, const GapOptions& o)
      : ac_(ac), flights_(flights), base_(base), o_(o) {}

  // Full-data fit of an effect set (the lag chosen by the best misfit).
  // The base fit uses the global start; the others start from the base MAP point.
  SetFit FitAll(const EffectSet& s) const {
    FitStart st = StartFromBase();
    if (base_fit_.model) {
      st.from = base_fit_.model.get();
      st.from_x = &base_fit_.x;
    }
    return FitProfiled(s, flights_, st, base_fit_.files.empty());
  }

  // Held-out misfits (penalised), by folds over flights. A lag is profiled on
  // all flights once (`lag`: its stream and steps) and held.
  HeldOutMisfit HeldOut(const EffectSet& s, const FitSummary& form = {}) const {
    const StreamShift lag = form.lag;
    const model::ModelOptions mo = WithFormOf(model_options(s), form);
    const int n = static_cast<int>(flights_.size());
    const int k = std::min(o_.folds, n);
    HeldOutMisfit out;
    out.per_flight.assign(n, NAN);
    out.blocks.resize(n);
    for (int fold = 0; fold < k; ++fold) {
      std::vector<trajectory::FlightSeries> train, test;
      std::vector<int> test_idx;
      for (int i = 0; i < n; ++i) {
        if (i % k == fold) {
          test.push_back(flights_[i]);
          test_idx.push_back(i);
        } else {
          train.push_back(flights_[i]);
        }
      }
      const SetFit tr = FitSet(ac_, train, mo, lag, StartFromBase(), false);
      FitStart st = StartFromBase();
      st.fix_globals = true;
      st.globals = tr.globals;
      const SetFit te = FitSet(ac_, test, mo, lag, st, false);
      for (size_t j = 0; j < test_idx.size(); ++j) {
        const int i = test_idx[j];
        const double penalty = PenalisedMisfit(0.0, s, flights_[i]);
        out.per_flight[i] = te.summary.misfit.per_flight[j] + penalty;
        const int nb = BlocksOf(flights_[i]);
        std::vector<double> sum(nb, 0.0);
        std::vector<int> count(nb, 0);
        for (const StepMisfit& m : te.misfits) {
          if (m.flight != static_cast<int>(j)) continue;
          const int blk = std::clamp(static_cast<int>(m.time_fraction * nb), 0, nb - 1);
          sum[blk] += m.total();
          ++count[blk];
        }
        for (int blk = 0; blk < nb; ++blk) out.blocks[i].push_back(count[blk] ? sum[blk] / count[blk] + penalty : NAN);
      }
    }
    return out;
  }

  // Gain of `s` over `reference_set` (held-out misfit per step).
  // reference_set: the effects of the model `s` is compared with (its added
  // parameters carry the penalty when scored in sample).
  // Cross-validated: the gain is the mean over the held-out blocks of the
  // paired difference (reference - s), its standard error the blocks' spread.
  // A pair covers the same steps of the same withheld flight, predicted with
  // globals fitted on other flights, so the pairing cancels the observation
  // noise both share and leaves what the effect changes.
  Scored Score(const EffectSet& s, const EffectSet& reference_set, const HeldOutMisfit& reference_held_out,
               const SetFit& full, const SetFit& reference_full) const {
    Scored sc;
    const int n = static_cast<int>(flights_.size());
    if (static_cast<size_t>(n) >= kMinCrossValidationFlights) {
      sc.held = HeldOut(s, full.summary);
      const PairedGain g = ComparePaired(reference_held_out, sc.held);
      sc.gain = g.pairs ? g.gain : 0.0;
      sc.se = g.se;
      sc.score = g.score;
      sc.cross_validated = true;
    } else {  // too few flights: in-sample gain less a BIC penalty for every added parameter
      const double steps = std::max(1, full.summary.misfit.steps);
      const int added = AddedParameters(s, reference_set, flights_);
      sc.gain = reference_full.summary.misfit.per_step - full.summary.misfit.per_step - added * std::log(steps) / steps;
    }
    return sc;
  }

  void set_base(const SetFit& b) { base_fit_ = b; }

  model::ModelOptions model_options(const EffectSet& s) const { return WithEffects(base_, s); }

 private:
  FitStart StartFromBase() const {
    FitStart st;
    if (base_fit_.files.empty()) return st;
    st.cd0 = std::max(base_fit_.summary.cd0, 1e-4);
    st.e = base_fit_.summary.e;
    for (size_t i = 0; i < base_fit_.files.size(); ++i) st.mass_by_file[base_fit_.files[i]] = base_fit_.flight_mass_kg[i];
    return st;
  }

  SetFit FitProfiled(const EffectSet& s, const std::vector<trajectory::FlightSeries>& flights, const FitStart& st,
                    bool global) const {
    // Profiled over the effects' forms: the config effect's retraction rule,
    // and a lag's shift and the stream it applies to (no shift is the same fit
    // for either stream: once).
    SetFit best;
    bool have = false;
    auto keep = [&](SetFit f) {
      if (!have || f.summary.misfit.per_step < best.summary.misfit.per_step) best = std::move(f);
      have = true;
    };
    const bool two_forms = HasAlternativeForm(s);
    for (bool at_acceleration : {false, true}) {
      if (at_acceleration && !two_forms) break;
      model::ModelOptions mo = model_options(s);
      mo.effects.config_at_acceleration = at_acceleration;
      keep(FitSet(ac_, flights, mo, {}, st, global && !at_acceleration));
      if (!HasDataShift(s)) continue;
      for (LagStream stream : AllLagStreams())
        for (int steps = -o_.max_lag_steps; steps <= o_.max_lag_steps; ++steps)
          if (steps != 0) keep(FitSet(ac_, flights, mo, {steps, stream}, st, false));
    }
    return best;
  }

  const aircraft::AircraftSpec& ac_;
  const std::vector<trajectory::FlightSeries>& flights_;
  model::ModelOptions base_;
  GapOptions o_;
  SetFit base_fit_;
};

// The reference: flights simulated (ste_sim's physics and ADS-B observation
// model) from the fitted base model: its C_D0 and e, each flight's fitted mass,
// randomised speed schedules as in ste_sim, no unmodelled effect, fuel burn as
// the model assumes it; `per_flight` simulated flights per data flight.
struct ReferenceSet {
  std::vector<trajectory::FlightSeries> flights;
  std::vector<double> mass_kg;  // the initial mass each was simulated with
};

ReferenceSet ReferenceFlights(const aircraft::AircraftSpec& ac, const SetFit& base, const model::ModelOptions& mo,
                              const GapOptions& o, int per_flight) {
  ReferenceSet out;
  int index = 0;
  for (size_t i = 0; i < base.flight_mass_kg.size(); ++i)
    for (int k = 0; k < per_flight; ++k, ++index) {
      sim::FleetOptions fo;
      fo.typecode = ac.typecode;
      fo.seed = o.seed;
      fo.cd0 = std::max(base.summary.cd0, kMinReferenceCd0);
      fo.oswald_e = base.summary.e;
      fo.mass_min_kg = fo.mass_max_kg =
          std::clamp(base.flight_mass_kg[i], ac.oew_kg * kMinReferenceMassOverOew, ac.mtow_kg);
      fo.base.effects.fuelburn = mo.fuel_burn ? 1.0 : 0.0;
      fo.base.obs_interval_s = base.model->flights[i].dt_s;  // the data's update interval
      fo.base.start_alt_ft = std::min(o.preprocess.climb_floor_ft - kReferenceStartBelowWindow_ft, kReferenceMaxStart_ft);
      fo.base.end_alt_ft = o.preprocess.climb_ceiling_ft + kReferenceEndAboveWindow_ft;
      try {
        const sim::SimulatedFlight sf = sim::SimulateFleetFlight(ac, fo, index);
        trajectory::FlightSeries fs = trajectory::Preprocess(sf.observed, o.preprocess);
        fs.file = "reference_" + std::to_string(index);
        out.flights.push_back(std::move(fs));
        out.mass_kg.push_back(fo.mass_min_kg);
      } catch (const std::exception&) {
        // A reference the aircraft cannot fly (fitted mass or drag too high) is left out.
      }
    }
  return out;
}

// f(i) for i in [0, n) on `workers` threads, each taking the next index when
// it is done (fits differ in cost: a lag profile is nine fits); results in
// index order. The first exception thrown by f is rethrown here.
template <typename R, typename F>
std::vector<R> ParallelMap(int n, int workers, F f) {
  std::vector<R> out(n);
  std::atomic<int> next{0};
  std::mutex m;
  std::exception_ptr error;
  auto work = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        out[i] = f(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(m);
        if (!error) error = std::current_exception();
      }
    }
  };
  internal::RunOnThreads(workers, work);
  if (error) std::rethrow_exception(error);
  return out;
}

std::string Fmt(double v, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The in-sample evidence of a fit `with` an effect against the fit it extends.
void SetInSample(const SetFit& extended, const SetFit& with, int added_parameters, Candidate* c) {
  c->in_sample_gain = extended.summary.misfit.per_step - with.summary.misfit.per_step;
  c->lr_statistic = c->in_sample_gain * extended.summary.misfit.steps;
  c->added_parameters = added_parameters;
}

// The reference at the data's own noise (diagnose.h): each observation channel
// of the reference flights' misfits scaled by the ratio of the data's
// short-range residual variance to theirs, the ratios in rep->noise_ratio;
// unscaled, with a note, on a grid too coarse to tell noise from misfit.
void ScaleReferenceToDataNoise(const std::vector<trajectory::FlightSeries>& flights,
                               const std::vector<StepMisfit>& data, std::vector<StepMisfit>* reference,
                               GapReport* rep) {
  std::vector<double> dts;
  for (const auto& f : flights) dts.push_back(f.dt_s);
  std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
  const double dt = dts[dts.size() / 2];
  if (dt <= kNoiseLagMaxDt_s) {
    const int lag = std::max(1, static_cast<int>(std::lround(kNoiseLag_s / dt)));
    const auto hf_data = HighFrequencyVariance(data, lag);
    const auto hf_reference = HighFrequencyVariance(*reference, lag);
    for (int c = 0; c < kNumChannels; ++c) {
      const double ratio = hf_data[c] / hf_reference[c];
      if (kScaledChannel[c] && std::isfinite(ratio) && ratio > 0) rep->noise_ratio[c] = ratio;
    }
  } else {
    rep->notes.push_back({NoteCode::kNoiseLevelNotMeasured,
                          "update interval " + Fmt(dt, 1) + " s: the data's own noise level cannot be told from " +
                              "their misfit at this spacing; the reference is the simulated flights' unscaled"});
  }
  for (StepMisfit& m : *reference)
    for (int c = 0; c < kNumChannels; ++c) m.sq[c] *= rep->noise_ratio[c];
}

// The reference-polar check (reference_polar.h): with the base fit's C_D0
// outside the published span, the base model and each candidate are refitted
// with the published values as the prior of C_D0. A lag candidate is left out
// (its fit trims steps, so its cost is not comparable), and so is one that is
// not identifiable (Candidate::not_identifiable).
ReferencePolarCheck CheckAgainstPublishedPolars(const aircraft::AircraftSpec& ac,
                                                const std::vector<trajectory::FlightSeries>& flights,
                                                const model::ModelOptions& base_options, const GapOptions& o,
                                                const SetFit& base, const std::vector<Candidate>& candidates) {
  if (!OutsidePublishedCleanSpan(base.summary.cd0)) return CheckReferencePolar(base.summary, {}, {});
  if (o.progress) o.progress("reference polar: refits with the published prior on C_D0");
  Diagnoser dr(ac, flights, WithPublishedCd0Prior(base_options), o);
  dr.set_base(base);
  const FitSummary base_with_reference = dr.FitAll({}).summary;
  std::vector<const Candidate*> todo;
  for (const Candidate& c : candidates)
    if (c.applicable && !HasDataShift(c.effects) && c.not_identifiable.empty()) todo.push_back(&c);
  const int n_candidates = static_cast<int>(o.candidates.size());
  const std::vector<ReferenceCandidate> fits =
      ParallelMap<ReferenceCandidate>(static_cast<int>(todo.size()), kWorkers, [&](int i) {
        ReferenceCandidate rc;
        rc.effect = todo[i]->effects.front();
        rc.fit = todo[i]->fit;
        rc.added_parameters = std::max(1, todo[i]->added_parameters);
        rc.min_gain = kReferencePolarGainShare * LikelihoodRatioThreshold(o, n_candidates, rc.added_parameters);
        rc.fit_with_reference = dr.FitAll({rc.effect}).summary;
        return rc;
      });
  return CheckReferencePolar(base.summary, base_with_reference, fits);
}

// Before the best candidate is named it must beat the runner-up (the next one
// that passes) on the same withheld blocks. If it does not, the data do not
// ask for the richer of the two: the one adding fewer parameters is named
// (ties: the larger gain), and two members of one confounded family are
// reported as the family, with what would separate them. Needs the
// candidates ranked (those that pass first); scored in sample (fewer than 3
// flights), nothing is compared.
template <typename HeldOf, typename Passes>
void SeparateTheBestTwo(HeldOf held_of, double score_needed, Passes passes, GapReport* rep) {
  std::vector<Candidate>& c = rep->candidates;
  if (c.size() < 2 || !passes(c[0]) || !passes(c[1]) || !c[0].cross_validated) return;
  PairedGain pg = ComparePaired(held_of(c[1].effects), held_of(c[0].effects));
  if (pg.score < score_needed && c[1].added_parameters < c[0].added_parameters) {
    std::swap(c[0], c[1]);
    pg.gain = -pg.gain;
    pg.score = -pg.score;
  }
  Separation& sep = rep->separation;
  sep.first = c[0].effect;
  sep.second = c[1].effect;
  sep.paired = pg;
  sep.separated = pg.score >= score_needed;
  if (sep.separated) return;
  const Effect a = c[0].effects.front(), b = c[1].effects.front();
  const ConfoundedFamily* family = FamilyOf(a);
  const std::string versus = sep.first + " and " + sep.second + " explain the misfit alike (paired held-out score " +
                             Fmt(pg.score, 2) + " of " + sep.first + " against " + sep.second + ", below " +
                             Fmt(score_needed, 2) + ")";
  if (family && family == FamilyOf(b)) {
    sep.family = family->name;
    sep.separated_by = family->separated_by;
    rep->notes.push_back({NoteCode::kFamilyNotSeparated,
                          versus + ": an effect of the '" + sep.family +
                              "' family is there, these data do not say which (" + sep.first + " is named as " +
                              (c[0].added_parameters < c[1].added_parameters ? "the one with fewer parameters"
                                                                              : "the larger gain") +
                              "); " + sep.separated_by + " would separate them",
                          versus});
  } else {
    rep->notes.push_back({NoteCode::kRunnerUpNotExcluded,
                          versus + ": " + sep.first + " is named as " +
                              (c[0].added_parameters < c[1].added_parameters ? "the one with fewer parameters"
                                                                              : "the larger gain") +
                              ", but " + sep.second + " is not excluded",
                          versus});
  }
}

}  // namespace

double ScoreThreshold(const GapOptions& o) {
  if (o.min_score > 0) return o.min_score;
  if (!(o.held_out_alpha > 0 && o.held_out_alpha < 0.5)) throw std::invalid_argument("held_out_alpha must lie in (0, 0.5)");
  return diagnostics::InverseNormalCdf(1.0 - o.held_out_alpha);
}

double LikelihoodRatioThreshold(const GapOptions& o, int candidates, int added) {
  if (added <= 0) return 0.0;
  if (!(o.family_alpha > 0 && o.family_alpha < 1)) throw std::invalid_argument("family_alpha must lie in (0, 1)");
  return diagnostics::ChiSquareQuantile(1.0 - o.family_alpha / std::max(1, candidates), added);
}

namespace {

// A candidate with its full-data fit and held-out misfits, kept so that the
// greedy steps reuse them instead of fitting the chosen set again.
struct Evaluated {
  Candidate c;
  SetFit full;
  HeldOutMisfit held;
};

// One diagnosis, as its stages: the base fit; the reference and the gap; each
// candidate against the base model; the tests and the ranking; the greedy
// combination; the reference-polar attribution; the notes. Each stage reads
// what the earlier ones left in the members and adds to the report.
class DiagnosisRun {
 public:
  DiagnosisRun(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
               const model::ModelOptions& base_options, const GapOptions& o)
      : ac_(ac), flights_(flights), base_options_(base_options), o_(o), d_(ac, flights, base_options, o),
        n_candidates_(static_cast<int>(o.candidates.size())), score_needed_(ScoreThreshold(o)) {}

  GapReport Run() {
    const auto t0 = std::chrono::steady_clock::now();
    DescribeFlights();
    if (FitBase()) {
      MeasureReferenceAndGap();
      EvaluateCandidates();
      Rank();
      EffectSet chosen = CombineGreedily();
      if (chosen.empty()) AttributeOnReferencePolar(&chosen);
      else RunReferencePolarCheck();
      Conclude(chosen);
      AnnotateCandidates(chosen);
    }
    rep_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::move(rep_);
  }

 private:
  void Progress(const std::string& msg) const {
    if (!o_.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex_);
    o_.progress(msg);
  }

  void DescribeFlights() {
    rep_.typecode = ac_.typecode;
    rep_.flights = static_cast<int>(flights_.size());
    for (const auto& f : flights_) {
      rep_.flight_names.push_back(f.file);
      rep_.steps += static_cast<int>(f.size());
    }
  }

  // The base model's fit. False when it did not converge: the misfit of a
  // model that was not fitted says nothing about what the model lacks, so the
  // report then has no reference, no candidates and no verdict.
  bool FitBase() {
    Progress("base fit");
    base_ = d_.FitAll({});
    d_.set_base(base_);
    rep_.base = base_.summary;
    rep_.before = base_.summary.misfit;
    if (base_.summary.converged) return true;
    rep_.verdict_basis = VerdictBasis::kBaseFitFailed;
    rep_.verdict = {"none"};
    rep_.notes.push_back({NoteCode::kBaseFitNotConverged,
                          "the base fit did not converge (cost " + Fmt(base_.summary.cost, 1) +
                              "): no diagnosis is made; check the data (units, a climb the type can fly) before the gap"});
    rep_.reference.per_step = rep_.gap_before = rep_.gap_after = rep_.gap_se = NAN;
    rep_.after = rep_.before;
    rep_.after_fit = base_.summary;
    rep_.steps_before = rep_.steps_after = base_.misfits;
    rep_.reference_polar = CheckReferencePolar(base_.summary, {}, {});
    return false;
  }

  // Flights simulated from the fitted base model, fitted from the values they
  // were simulated with (a local solve, no global search). Returns how many
  // could be simulated, and their fit.
  std::pair<size_t, SetFit> SimulateAndFitReference() const {
    const ReferenceSet ref = ReferenceFlights(ac_, base_, base_options_, o_, o_.reference_per_flight);
    std::pair<size_t, SetFit> out{ref.flights.size(), SetFit{}};
    if (ref.flights.empty()) return out;
    FitStart st;
    st.cd0 = std::max(base_.summary.cd0, kMinReferenceCd0);
    st.e = base_.summary.e;
    for (size_t j = 0; j < ref.flights.size(); ++j) st.mass_by_file[ref.flights[j].file] = ref.mass_kg[j];
    out.second = FitSet(ac_, ref.flights, base_options_, {}, st, false);
    return out;
  }

  // The reference, scaled to the data's noise, the gap against it and whether
  // it is significant, and where it lies. The reference and the base model's
  // held-out misfits are independent: the reference on a second thread.
  void MeasureReferenceAndGap() {
    Progress("reference: flights simulated from the fitted model; cross-validating the base model");
    std::pair<size_t, SetFit> reference_result;
    ParallelMap<int>(2, 2, [&](int task) {
      if (task == 0)
        reference_result = SimulateAndFitReference();
      else if (flights_.size() >= kMinCrossValidationFlights)
        base_held_out_ = d_.HeldOut({});
      return 0;
    });
    const auto& [n_reference, reference_fit] = reference_result;
    // The reference at the data's own noise level: each channel of the simulated
    // reference scaled by how much noisier the data's residuals are than the
    // reference flights' at high frequency (misfit.h, HighFrequencyVariance).
    // The simulated observation model is one author's guess at ADS-B noise
    // (quantisation, stale repeats, update pattern); an effect has a shape over
    // tens of seconds and hardly shows step to step, so the scaled reference is
    // what the base model should leave on these data without any effect.
    ref_misfits_ = reference_fit.misfits;
    if (n_reference > 0) {
      rep_.reference_simulated = reference_fit.summary.misfit;
      ScaleReferenceToDataNoise(flights_, base_.misfits, &ref_misfits_, &rep_);
      rep_.reference = Measure(ref_misfits_, static_cast<int>(n_reference));
    } else {
      rep_.notes.push_back({NoteCode::kNoReferenceFlight,
                            "no reference flight could be simulated from the fitted model (it cannot climb): "
                            "the gap is not defined; candidates are still scored against the base model"});
      rep_.reference.per_step = NAN;
    }
    const size_t wanted = flights_.size() * o_.reference_per_flight;
    if (n_reference < wanted && n_reference > 0)
      rep_.notes.push_back({NoteCode::kReferenceFlightsMissing,
                            std::to_string(wanted - n_reference) +
                                " reference flight(s) could not be simulated and were left out"});
    // The gap and whether it is significant (block means, both sets).
    rep_.gap_before = rep_.before.per_step - rep_.reference.per_step;
    const auto [mb, sb] = BlockMean(base_.misfits);
    const auto [mr, sr] = BlockMean(ref_misfits_);
    const double se = std::sqrt(sb * sb + sr * sr);
    rep_.gap_se = se;
    rep_.gap_significant =
        rep_.gap_before > o_.min_gap_se * se && rep_.gap_before > o_.min_gap_share * rep_.reference.per_step;
    rep_.where = WhereIsTheGap(base_.misfits, rep_.reference.channel, rep_.flight_names);
  }

  // Why a candidate cannot apply to these data ("" if it can): what it would
  // fit is measured in every flight.
  std::string NotApplicable(Effect e) const {
    const bool applies_to_none =
        std::none_of(flights_.begin(), flights_.end(), [&](const auto& f) { return e->AppliesTo(f); });
    return applies_to_none ? e->WhyNotApplicable() : "";
  }

  // One candidate against the base model: its full-data fit, its held-out
  // score, its in-sample evidence on the same optimiser path, and its notes.
  Evaluated Evaluate(Effect e) const {
    Evaluated ev;
    Candidate& c = ev.c;
    c.effect = ToString(e);
    c.effects = {e};
    c.note = NotApplicable(e);
    if (!c.note.empty()) {
      c.applicable = false;
      return ev;
    }
    const EffectSet s = {e};
    ev.full = d_.FitAll(s);
    const SetFit& full = ev.full;
    c.fit = full.summary;
    c.gap_after = full.summary.misfit.per_step - rep_.reference.per_step;
    c.cd0_shift = full.summary.cd0 - base_.summary.cd0;
    c.e_shift = full.summary.e - base_.summary.e;
    // The base model refitted from where the candidate ended: both on one
    // optimiser path, so that a candidate whose fit only found a better point
    // of the base model's own parameters (e off its bound, other masses) is
    // not credited with it. A lag's fit is on shifted, trimmed flights: no
    // start for the base.
    SetFit base_refit;
    const SetFit* base_on_path = &base_;
    if (!e->is_data_shift() && full.model && full.summary.converged) {
      FitStart st;
      st.from = full.model.get();
      st.from_x = &full.x;
      base_refit = FitSet(ac_, flights_, base_options_, {}, st, false);
      if (base_refit.summary.converged && base_refit.summary.misfit.per_step < base_.summary.misfit.per_step) {
        c.base_refit_gain = base_.summary.misfit.per_step - base_refit.summary.misfit.per_step;
        base_on_path = &base_refit;
      }
    }
    Scored sc = d_.Score(s, {}, base_held_out_, full, *base_on_path);
    ev.held = std::move(sc.held);
    c.cv_gain = sc.gain;
    c.cv_gain_se = sc.se;
    SetInSample(*base_on_path, full, AddedParameters(s, {}, flights_), &c);
    if (c.base_refit_gain > kNegligibleGainShare * base_.summary.misfit.per_step)
      AddNote(&c, "the base model refitted from this fit's point removes " + Fmt(c.base_refit_gain) +
                      " per step itself (the optimiser's, not the effect's): the in-sample gain is measured against that fit");
    c.score = sc.score;
    c.cross_validated = sc.cross_validated;
    DescribeForm(e, full.summary, &c);
    MarkImplausible(&c);
    c.not_identifiable = e->NotIdentifiable();
    return ev;
  }

  // The notes on a candidate's fitted form: the shape it took, and how far
  // each parameter moved from its prior, in prior sd.
  void DescribeForm(Effect e, const FitSummary& fit, Candidate* c) const {
    std::string shifts;
    for (const auto& [name, v] : fit.parameters) {
      const double z = PriorDistance(name, v, base_options_);
      if (std::fabs(z) >= kPriorShiftSd) shifts += (shifts.empty() ? "" : "; ") + name + " " + Fmt(v) + " (" + Fmt(z, 1) +
                                         " prior sd from its prior mean)";
    }
    const std::string no_mark = e->NoMarkPossible(flights_);
    if (!no_mark.empty()) AddNote(c, no_mark);
    if (e->has_alternative_form()) AddNote(c, e->FormNote(fit.flaps_at_acceleration));
    if (e->is_data_shift())
      AddNote(c, "best shift " + std::to_string(fit.lag.steps) + " step(s) of the " + ToString(fit.lag.stream) +
                     (fit.lag.stream == LagStream::kGroundspeed ? " (against altitude and vertical rate)" : " (against altitude)"));
    c->prior_shifts = shifts;
    if (!shifts.empty()) AddNote(c, "moves against its prior: " + shifts);
  }

  // Every candidate, one at a time, on kWorkers threads (their fits are independent).
  void EvaluateCandidates() {
    gain_needed_ = o_.min_gain_share * rep_.before.per_step;
    const std::vector<Effect> todo = o_.candidates;
    std::vector<Evaluated> evaluated =
        ParallelMap<Evaluated>(static_cast<int>(todo.size()), kWorkers, [&](int i) {
          Progress(std::string("candidate ") + ToString(todo[i]) + " (" + std::to_string(i + 1) + "/" +
                   std::to_string(todo.size()) + ")");
          return Evaluate(todo[i]);
        });
    for (Evaluated& ev : evaluated) {
      rep_.candidates.push_back(ev.c);
      if (ev.c.applicable) cache_[ev.c.effects] = std::move(ev);
    }
  }

  // An effect explains part of the misfit when its in-sample likelihood ratio
  // says it is there, its held-out score says the gain carries to withheld
  // flights, and the gain is a share of the misfit worth naming. The gap
  // against the reference is not a gate: it is noisier than the paired comparison.
  // Held out and in sample: per-flight parameters refitted on a withheld
  // flight can absorb what globals fitted without it miss (per-flight winds can
  // show a large held-out gain with almost no in-sample gain); that is not an
  // explanation.
  bool PassesHeldOut(const Candidate& c) const {
    return c.cross_validated && c.score >= score_needed_ && c.cv_gain >= gain_needed_;
  }
  bool PassesInSample(const Candidate& c) const {
    return c.in_sample_gain >= gain_needed_ &&
           c.lr_statistic >= LikelihoodRatioThreshold(o_, n_candidates_, c.added_parameters);
  }
  bool PassesTests(const Candidate& c) const {
    if (!c.applicable || !c.implausible.empty() || !(c.cv_gain > 0)) return false;
    // One or two flights: no cross-validation, so a larger in-sample gain is asked for.
    if (!c.cross_validated) return c.cv_gain >= kInSampleGainFactor * gain_needed_;
    return PassesHeldOut(c) && PassesInSample(c);
  }
  bool Passes(const Candidate& c) const { return PassesTests(c) && c.not_identifiable.empty(); }

  // Ranked: the candidates that pass first, by the misfit they remove (a large
  // gain that varies over the climb explains more than a small steady one),
  // then the others by score (by gain when not cross-validated). Those that
  // pass but are not identifiable are listed; the best two are compared.
  void Rank() {
    auto ranks_before = [&](const Candidate& a, const Candidate& b) {
      if (a.applicable != b.applicable) return a.applicable;
      const bool pa = Passes(a), pb = Passes(b);
      if (pa != pb) return pa;
      if (pa || !a.cross_validated) return a.cv_gain > b.cv_gain;
      return a.score > b.score;
    };
    std::stable_sort(rep_.candidates.begin(), rep_.candidates.end(), ranks_before);
    for (const Candidate& c : rep_.candidates)
      if (PassesTests(c) && !c.not_identifiable.empty()) {
        rep_.unidentified.push_back(c.effects);
        rep_.notes.push_back({NoteCode::kPassesButNotIdentifiable,
                              c.effect + " passes the misfit tests (gain " + Fmt(c.cv_gain) +
                                  " per step held out) but is not named: " + c.not_identifiable +
                                  ". Something of its kind is in these flights (a per-flight error of the energy "
                                  "balance)",
                              c.effect});
      }
    SeparateTheBestTwo([&](const EffectSet& effects) -> const HeldOutMisfit& { return cache_.at(effects).held; },
                       score_needed_, [&](const Candidate& c) { return Passes(c); }, &rep_);
  }

  // A combination `s` against the chosen set `prev` (fit `cur`, held-out `cur_held`).
  Evaluated Combine(const EffectSet& s, const SetFit& cur, const HeldOutMisfit& cur_held, const EffectSet& prev) const {
    Evaluated ev;
    ev.full = d_.FitAll(s);
    Scored sc = d_.Score(s, prev, cur_held, ev.full, cur);
    ev.held = std::move(sc.held);
    Candidate& cc = ev.c;
    cc.effect = ToString(s);
    cc.effects = s;
    cc.cv_gain = sc.gain;
    cc.cv_gain_se = sc.se;
    SetInSample(cur, ev.full, AddedParameters(s, prev, flights_), &cc);
    cc.score = sc.score;
    cc.cross_validated = sc.cross_validated;
    cc.fit = ev.full.summary;
    cc.gap_after = ev.full.summary.misfit.per_step - rep_.reference.per_step;
    cc.cd0_shift = ev.full.summary.cd0 - base_.summary.cd0;
    cc.e_shift = ev.full.summary.e - base_.summary.e;
    MarkImplausible(&cc);
    return ev;
  }

  // The verdict on the misfit: the first-ranked candidate if it passes, then
  // greedily the next effect given the ones chosen (the combinations of a step
  // two at a time, the chosen set's fits reused). Empty when none passes.
  EffectSet CombineGreedily() {
    EffectSet chosen;
    const bool measurable = std::isfinite(rep_.gap_se) || ref_misfits_.empty();
    if (rep_.candidates.empty() || !measurable || !Passes(rep_.candidates.front())) {
      rep_.after = rep_.before;
      rep_.after_fit = base_.summary;
      rep_.steps_after = base_.misfits;
      return chosen;
    }
    chosen = rep_.candidates.front().effects;
    SetFit current = cache_.at(chosen).full;
    HeldOutMisfit current_held = cache_.at(chosen).held;
    while (static_cast<int>(chosen.size()) < o_.max_effects) {
      std::vector<EffectSet> sets;
      for (const Candidate& c : rep_.candidates) {
        if (!c.applicable || Contains(chosen, c.effects.front())) continue;
        EffectSet s = chosen;
        s.push_back(c.effects.front());
        sets.push_back(s);
      }
      const std::vector<Evaluated> results =
          ParallelMap<Evaluated>(static_cast<int>(sets.size()), kWorkers, [&](int i) {
            Progress("combination " + ToString(sets[i]));
            return Combine(sets[i], current, current_held, chosen);
          });
      const Evaluated* best = nullptr;
      for (const Evaluated& ev : results) {  // in candidate order, as before
        const Candidate& cc = ev.c;
        rep_.combination.push_back(cc);
        if (Passes(cc) && (!best || cc.cv_gain > best->c.cv_gain)) best = &ev;
      }
      if (!best) break;
      chosen = best->c.effects;
      current = best->full;
      current_held = best->held;
    }
    rep_.after = current.summary.misfit;
    rep_.after_fit = current.summary;
    rep_.steps_after = current.misfits;
    rep_.verdict_basis = VerdictBasis::kMisfit;
    return chosen;
  }

  // Effects without a mark on the residuals (a thrust level) can still show in
  // the polar: a C_D0 outside every published clean value is evidence,
  // checked against the candidates' fits. It never overrides a verdict of the misfit.
  void RunReferencePolarCheck() {
    rep_.reference_polar = CheckAgainstPublishedPolars(ac_, flights_, base_options_, o_, base_, rep_.candidates);
    if (rep_.reference_polar.applied)
      rep_.notes.push_back({NoteCode::kReferencePolar, "reference polar: " + rep_.reference_polar.note});
  }

  // With no verdict from the misfit, the candidate named on the reference polar, if any.
  void AttributeOnReferencePolar(EffectSet* chosen) {
    RunReferencePolarCheck();
    if (rep_.reference_polar.candidate.empty()) return;
    const EffectSet& named = rep_.reference_polar.candidate_effects;
    chosen->insert(chosen->end(), named.begin(), named.end());
    const Evaluated& ev = cache_.at(named);
    rep_.after = ev.full.summary.misfit;
    rep_.after_fit = ev.full.summary;
    rep_.steps_after = ev.full.misfits;
    rep_.verdict_basis = VerdictBasis::kReferencePolar;
  }

  // The verdict, the gap after it and its shrink, and what the report says of them.
  void Conclude(const EffectSet& chosen) {
    rep_.steps_before = base_.misfits;
    rep_.steps_reference = ref_misfits_;
    rep_.score_threshold = score_needed_;
    // One or two flights: scored in sample, against three times the share (see PassesTests).
    rep_.gain_threshold =
        (flights_.size() >= kMinCrossValidationFlights ? 1.0 : kInSampleGainFactor) * o_.min_gain_share *
        rep_.before.per_step;
    rep_.chosen = chosen;
    for (Effect e : chosen) rep_.verdict.push_back(ToString(e));
    if (rep_.verdict.empty()) rep_.verdict.push_back("none");
    rep_.gap_after = rep_.after.per_step - rep_.reference.per_step;
    rep_.shrink = rep_.gap_before > 0 ? 1.0 - std::max(0.0, rep_.gap_after) / rep_.gap_before : 0.0;
    if (ref_misfits_.empty()) {
      // said when the reference was measured
    } else if (!std::isfinite(rep_.gap_se))
      rep_.notes.push_back({NoteCode::kTooFewSteps, "too few steps (" + std::to_string(base_.misfits.size()) +
                                                        ") to measure the noise of the gap: no effect can be diagnosed"});
    else if (!rep_.gap_significant && rep_.verdict_basis != VerdictBasis::kMisfit && !rep_.unidentified.empty())
      rep_.notes.push_back({NoteCode::kGapWithinNoise,
                            "the gap against the reference is within its noise; no effect is named, but the "
                            "candidate(s) above that are not identifiable improve the held-out fit"});
    else if (!rep_.gap_significant && rep_.verdict_basis != VerdictBasis::kMisfit)
      rep_.notes.push_back({NoteCode::kGapWithinNoise,
                            "the misfit is within the reference level's noise and no effect improves the held-out "
                            "fit: the residuals are consistent with the base model"});
    else if (!rep_.gap_significant)
      rep_.notes.push_back({NoteCode::kGapWithinNoise,
                            "the gap against the reference is within its noise, but the effect(s) improve the "
                            "held-out fit of these flights"});
    if (flights_.size() < kMinCrossValidationFlights)
      rep_.notes.push_back({NoteCode::kInSampleScoring,
                            "fewer than 3 flights: candidates are scored in sample with a BIC penalty, not "
                            "cross-validated"});
  }

  // What each candidate not in the verdict shows: a held-out gain its
  // in-sample fit does not confirm, or no mark on these data at all.
  void AnnotateCandidates(const EffectSet& chosen) {
    for (Candidate& c : rep_.candidates) {
      if (!c.applicable || Contains(chosen, ParseEffects(c.effect).front())) continue;
      if (PassesHeldOut(c) && !PassesInSample(c))
        AddNote(&c, "improves the held-out fit (gain " + Fmt(c.cv_gain) + " per step) but not the fit of all flights (" +
                        Fmt(c.in_sample_gain) + " per step, likelihood ratio " + Fmt(c.lr_statistic, 1) + " for " +
                        std::to_string(c.added_parameters) + " parameter(s), bound " +
                        Fmt(LikelihoodRatioThreshold(o_, n_candidates_, c.added_parameters), 1) +
                        "): its per-flight parameters absorb what globals fitted without a flight miss; not counted");
      const bool no_mark =
          c.cross_validated ? std::fabs(c.score) < kNoMarkScore
                            : std::fabs(c.cv_gain) < kNegligibleGainShare * rep_.before.per_step;
      if (!no_mark) continue;
      // The effect leaves no mark on the residuals of these data: not identifiable from them.
      const Effect e = c.effects.front();
      const std::string why = e->NoMarkReason();
      AddNote(&c, "no mark on the residuals: not identifiable from these data" + why);
      if (!c.prior_shifts.empty())
        rep_.notes.push_back({NoteCode::kMovesAgainstPrior,
                              c.effect + ": no mark on the residuals, but its parameter moves against its prior: " +
                                  c.prior_shifts,
                              c.effect});
    }
  }

  const aircraft::AircraftSpec& ac_;
  const std::vector<trajectory::FlightSeries>& flights_;
  const model::ModelOptions& base_options_;
  const GapOptions& o_;
  Diagnoser d_;
  const int n_candidates_;
  const double score_needed_;
  double gain_needed_ = 0;
  GapReport rep_;
  SetFit base_;
  HeldOutMisfit base_held_out_;
  std::vector<StepMisfit> ref_misfits_;  // the reference flights' misfits, scaled to the data's noise
  std::map<EffectSet, Evaluated> cache_;  // applicable candidates, by their effect set
  mutable std::mutex progress_mutex_;
};

}  // namespace

GapReport Diagnose(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
                   const model::ModelOptions& base_options, const GapOptions& o) {
  if (flights.empty()) throw std::invalid_argument("Diagnose: no flights");
  if (base_options.kind != model::ModelKind::kKinematic || base_options.mass_model != model::MassModel::kPerFlight)
    throw std::invalid_argument("Diagnose: the diagnosis extends the kinematic model with per-flight masses");
  return DiagnosisRun(ac, flights, base_options, o).Run();
}

}  // namespace ste::gap
