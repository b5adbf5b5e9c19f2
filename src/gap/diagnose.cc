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
#include "ste/internal/threads.h"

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

// How many prior sd an effect parameter lies from its prior mean (the model's
// table). The thrust level's prior is on its log, about the base model's level
// (the calibration, or 1 uncalibrated): log f ~ N(log f_base, kThrustCandidateLogSd).
double PriorZ(const std::string& name, double value, const model::ModelOptions& base) {
  if (name == "thrust_level")
    return std::log(value / base.thrust_level.mean) / model::kThrustCandidateLogSd;
  for (const model::EffectPrior& p : {model::kThrustFactorPrior, model::kFlapDcd0Prior, model::kFuelFactorPrior,
                                      model::kCriticalMachPrior, model::kDeltaTPrior})
    if (name == p.name) return (value - p.mean) / p.sd;
  return (value - model::kWindPrior.mean) / model::kWindPrior.sd;  // wind_sea_level_mps, wind_10000ft_mps
}

// Blocks per flight: one per 30 steps, at least one.
int BlocksOf(const trajectory::FlightSeries& f) { return std::max(1, static_cast<int>(f.size()) / 30); }

struct Scored {
  double gain = 0, se = 0, score = 0;
  bool cross_validated = false;
  HeldOutMisfit held;  // of the set scored (cross-validated only)
};

// A fit outside the physical bounds of its effect is not a finding (plausibility.h).
void MarkImplausible(Candidate* c) {
  c->implausible = Implausible(c->fit);
  if (!c->implausible.empty())
    c->note += (c->note.empty() ? "" : "; ") + std::string("not a finding, implausible: ") + c->implausible;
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
    const bool config = Contains(s, Effect::kConfig);
    for (bool at_acceleration : {false, true}) {
      if (at_acceleration && !config) break;
      model::ModelOptions mo = model_options(s);
      mo.effects.config_at_acceleration = at_acceleration;
      keep(FitSet(ac_, flights, mo, {}, st, global && !at_acceleration));
      if (!Contains(s, Effect::kLag)) continue;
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
std::vector<trajectory::FlightSeries> ReferenceFlights(const aircraft::AircraftSpec& ac, const SetFit& base,
                                                        const model::ModelOptions& mo, const GapOptions& o,
                                                        int per_flight) {
  std::vector<trajectory::FlightSeries> out;
  int index = 0;
  for (size_t i = 0; i < base.flight_mass_kg.size(); ++i)
    for (int k = 0; k < per_flight; ++k, ++index) {
      sim::FleetOptions fo;
      fo.typecode = ac.typecode;
      fo.seed = o.seed;
      fo.cd0 = std::max(base.summary.cd0, 0.005);
      fo.oswald_e = base.summary.e;
      fo.mass_min_kg = fo.mass_max_kg = std::clamp(base.flight_mass_kg[i], ac.oew_kg * 1.02, ac.mtow_kg);
      fo.base.effects.fuelburn = mo.fuel_burn ? 1.0 : 0.0;
      fo.base.obs_interval_s = base.model->flights[i].dt_s;  // the data's update interval
      fo.base.start_alt_ft = std::min(o.preprocess.climb_floor_ft - 1000.0, 1500.0);
      fo.base.end_alt_ft = o.preprocess.climb_ceiling_ft + 1500.0;
      try {
        const sim::SimulatedFlight sf = sim::SimulateFleetFlight(ac, fo, index);
        trajectory::FlightSeries fs = trajectory::Preprocess(sf.observed, o.preprocess);
        fs.file = "reference_" + std::to_string(index);
        out.push_back(std::move(fs));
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
    rep->notes.push_back("update interval " + Fmt(dt, 1) + " s: the data's own noise level cannot be told from " +
                         "their misfit at this spacing; the reference is the simulated flights' unscaled");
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
    if (c.applicable && c.effect != ToString(Effect::kLag) && c.not_identifiable.empty()) todo.push_back(&c);
  const int n_candidates = static_cast<int>(o.candidates.size());
  const std::vector<ReferenceCandidate> fits =
      ParallelMap<ReferenceCandidate>(static_cast<int>(todo.size()), kWorkers, [&](int i) {
        ReferenceCandidate rc;
        rc.effect = todo[i]->effect;
        rc.fit = todo[i]->fit;
        rc.min_gain = 0.5 * LikelihoodRatioThreshold(o, n_candidates, std::max(1, todo[i]->added_parameters));
        Effect e;
        FromString(rc.effect, &e);
        rc.fit_with_reference = dr.FitAll({e}).summary;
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
  PairedGain pg = ComparePaired(held_of(c[1].effect), held_of(c[0].effect));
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
  Effect a, b;
  FromString(sep.first, &a);
  FromString(sep.second, &b);
  const ConfoundedFamily* family = FamilyOf(a);
  const std::string versus = sep.first + " and " + sep.second + " explain the misfit alike (paired held-out score " +
                             Fmt(pg.score, 2) + " of " + sep.first + " against " + sep.second + ", below " +
                             Fmt(score_needed, 2) + ")";
  if (family && family == FamilyOf(b)) {
    sep.family = family->name;
    sep.separated_by = family->separated_by;
    rep->notes.push_back(versus + ": an effect of the '" + sep.family +
                         "' family is there, these data do not say which (" + sep.first + " is named as " +
                         (c[0].added_parameters < c[1].added_parameters ? "the one with fewer parameters"
                                                                         : "the larger gain") +
                         "); " + sep.separated_by + " would separate them");
  } else {
    rep->notes.push_back(versus + ": " + sep.first + " is named as " +
                         (c[0].added_parameters < c[1].added_parameters ? "the one with fewer parameters"
                                                                         : "the larger gain") +
                         ", but " + sep.second + " is not excluded");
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

GapReport Diagnose(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
                   const model::ModelOptions& base_options, const GapOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (flights.empty()) throw std::invalid_argument("Diagnose: no flights");
  if (base_options.kind != model::ModelKind::kKinematic || base_options.mass_model != model::MassModel::kPerFlight)
    throw std::invalid_argument("Diagnose: the diagnosis extends the kinematic model with per-flight masses");
  auto progress = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  GapReport rep;
  rep.typecode = ac.typecode;
  rep.flights = static_cast<int>(flights.size());
  for (const auto& f : flights) {
    rep.flight_names.push_back(f.file);
    rep.steps += static_cast<int>(f.size());
  }
  Diagnoser d(ac, flights, base_options, o);

  progress("base fit");
  const SetFit base = d.FitAll({});
  d.set_base(base);
  rep.base = base.summary;
  rep.before = base.summary.misfit;
  if (!base.summary.converged) {
    // The misfit of a model that was not fitted says nothing about what the
    // model lacks: no reference, no candidates, no verdict.
    rep.verdict_basis = kBaseFitFailed;
    rep.verdict = {"none"};
    rep.notes.push_back("the base fit did not converge (cost " + Fmt(base.summary.cost, 1) +
                        "): no diagnosis is made; check the data (units, a climb the type can fly) before the gap");
    rep.reference.per_step = rep.gap_before = rep.gap_after = rep.gap_se = NAN;
    rep.after = rep.before;
    rep.after_fit = base.summary;
    rep.steps_before = rep.steps_after = base.misfits;
    rep.reference_polar = CheckReferencePolar(base.summary, {}, {});
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
  }

  // The reference (simulated flights fitted from the values they were simulated
  // with: a local solve, no global search) and the base model's held-out
  // misfits are independent: the reference on a second thread.
  progress("reference: flights simulated from the fitted model; cross-validating the base model");
  auto simulate_and_fit_reference = [&] {
    const auto ref_flights = ReferenceFlights(ac, base, base_options, o, o.reference_per_flight);
    std::pair<size_t, SetFit> out{ref_flights.size(), SetFit{}};
    if (ref_flights.empty()) return out;
    FitStart st;
    st.cd0 = std::max(base.summary.cd0, 0.005);
    st.e = base.summary.e;
    for (const auto& f : ref_flights) {
      const int index = std::stoi(f.file.substr(f.file.rfind('_') + 1));
      st.mass_by_file[f.file] = std::clamp(base.flight_mass_kg[index / o.reference_per_flight], ac.oew_kg * 1.02, ac.mtow_kg);
    }
    out.second = FitSet(ac, ref_flights, base_options, {}, st, false);
    return out;
  };
  std::pair<size_t, SetFit> reference_result;
  HeldOutMisfit base_held_out;
  ParallelMap<int>(2, 2, [&](int task) {
    if (task == 0)
      reference_result = simulate_and_fit_reference();
    else if (flights.size() >= kMinCrossValidationFlights)
      base_held_out = d.HeldOut({});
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
  std::vector<StepMisfit> ref_misfits = reference_fit.misfits;
  if (n_reference > 0) {
    rep.reference_simulated = reference_fit.summary.misfit;
    ScaleReferenceToDataNoise(flights, base.misfits, &ref_misfits, &rep);
    rep.reference = Measure(ref_misfits, static_cast<int>(n_reference));
  } else {
    rep.notes.push_back("no reference flight could be simulated from the fitted model (it cannot climb): "
                        "the gap is not defined; candidates are still scored against the base model");
    rep.reference.per_step = NAN;
  }
  const size_t wanted = flights.size() * o.reference_per_flight;
  if (n_reference < wanted && n_reference > 0)
    rep.notes.push_back(std::to_string(wanted - n_reference) +
                        " reference flight(s) could not be simulated and were left out");

  // The gap and whether it is significant (block means, both sets).
  const std::vector<StepMisfit>& base_misfits = base.misfits;
  rep.gap_before = rep.before.per_step - rep.reference.per_step;
  const auto [mb, sb] = BlockMean(base_misfits);
  const auto [mr, sr] = BlockMean(ref_misfits);
  const double se = std::sqrt(sb * sb + sr * sr);
  rep.gap_se = se;
  rep.gap_significant = rep.gap_before > o.min_gap_se * se && rep.gap_before > o.min_gap_share * rep.reference.per_step;
  rep.where = WhereIsTheGap(base_misfits, rep.reference.channel, rep.flight_names);

  // Candidates, one at a time, against the base model.
  const bool any_airspeed_missing = std::any_of(flights.begin(), flights.end(),
                                                [](const auto& f) { return !trajectory::IsAirRelative(f.airspeed_source); });
  const bool any_temperature_missing = std::any_of(flights.begin(), flights.end(),
                                                   [](const auto& f) { return f.temperature_obs_K.empty(); });
  const bool any_roll_missing = std::any_of(flights.begin(), flights.end(),
                                            [](const auto& f) { return f.load_factor.empty(); });
  const bool any_turn = std::any_of(base_misfits.begin(), base_misfits.end(), [](const StepMisfit& s) {
    return std::fabs(s.track_rate_radps) > 0.5 * 0.017453292519943295;
  });
  // A candidate with its full-data fit and held-out misfits, kept so that the
  // greedy steps reuse them instead of fitting the chosen set again.
  struct Evaluated {
    Candidate c;
    SetFit full;
    HeldOutMisfit held;
  };
  std::map<std::string, Evaluated> cache;  // by ToString(effect set)
  std::mutex progress_mutex;
  auto progress_from_worker = [&](const std::string& msg) {
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress(msg);
  };
  auto evaluate = [&](Effect e) {
    Evaluated ev;
    Candidate& c = ev.c;
    c.effect = ToString(e);
    if (e == Effect::kWind && !any_airspeed_missing) {
      c.applicable = false;
      c.note = "every flight has airspeed: the wind is measured (groundspeed - airspeed), not fitted";
      return ev;
    }
    if (e == Effect::kTemperature && !any_temperature_missing) {
      c.applicable = false;
      c.note = "every flight has a temperature column: no ISA deviation to fit";
      return ev;
    }
    if (e == Effect::kBank && !any_roll_missing) {
      c.applicable = false;
      c.note = "every flight has a roll column: its load factor is in the base model";
      return ev;
    }
    const EffectSet s = {e};
    ev.full = d.FitAll(s);
    const SetFit& full = ev.full;
    c.fit = full.summary;
    c.gap_after = full.summary.misfit.per_step - rep.reference.per_step;
    c.cd0_shift = full.summary.cd0 - base.summary.cd0;
    c.e_shift = full.summary.e - base.summary.e;
    // The base model refitted from where the candidate ended: both on one
    // optimiser path, so that a candidate whose fit only found a better point
    // of the base model's own parameters (e off its bound, other masses) is
    // not credited with it. A lag's fit is on shifted, trimmed flights: no
    // start for the base.
    SetFit base_refit;
    const SetFit* base_on_path = &base;
    if (e != Effect::kLag && full.model && full.summary.converged) {
      FitStart st;
      st.from = full.model.get();
      st.from_x = &full.x;
      base_refit = FitSet(ac, flights, base_options, {}, st, false);
      if (base_refit.summary.converged && base_refit.summary.misfit.per_step < base.summary.misfit.per_step) {
        c.base_refit_gain = base.summary.misfit.per_step - base_refit.summary.misfit.per_step;
        base_on_path = &base_refit;
      }
    }
    Scored sc = d.Score(s, {}, base_held_out, full, *base_on_path);
    ev.held = std::move(sc.held);
    c.cv_gain = sc.gain;
    c.cv_gain_se = sc.se;
    SetInSample(*base_on_path, full, AddedParameters(s, {}, flights), &c);
    if (c.base_refit_gain > 0.01 * base.summary.misfit.per_step)
      c.note += (c.note.empty() ? "" : "; ") + std::string("the base model refitted from this fit's point removes ") +
                Fmt(c.base_refit_gain) + " per step itself (the optimiser's, not the effect's): the in-sample gain is " +
                "measured against that fit";
    c.score = sc.score;
    c.cross_validated = sc.cross_validated;
    // How far each parameter moved from its prior, in prior sd.
    std::string shifts;
    for (const auto& [name, v] : full.summary.parameters) {
      const double z = PriorZ(name, v, base_options);
      if (std::fabs(z) >= 2.0) shifts += (shifts.empty() ? "" : "; ") + name + " " + Fmt(v) + " (" + Fmt(z, 1) +
                                         " prior sd from its prior mean)";
    }
    if (e == Effect::kBank && !any_turn) c.note = "no turns in the data (track rate below 0.5 deg/s): no mark possible";
    if (e == Effect::kConfig)
      c.note = full.summary.flaps_at_acceleration
                   ? "flaps retracting where each flight's first acceleration starts (below 6,000 ft)"
                   : "flaps retracting at 4,000 ft";
    if (e == Effect::kLag)
      c.note = "best shift " + std::to_string(full.summary.lag.steps) + " step(s) of the " + ToString(full.summary.lag.stream) +
               (full.summary.lag.stream == LagStream::kGroundspeed ? " (against altitude and vertical rate)" : " (against altitude)");
    if (!shifts.empty()) c.note += (c.note.empty() ? "" : "; ") + std::string("moves against its prior: ") + shifts;
    MarkImplausible(&c);
    if (e == Effect::kWind || e == Effect::kTemperature)
      c.not_identifiable = std::string("a per-flight ") + (e == Effect::kWind ? "wind" : "ISA deviation") +
                           " fitted without " + (e == Effect::kWind ? "airspeed" : "a temperature column") +
                           " trades against the flight's mass and C_D0: its value is not identified";
    return ev;
  };
  // Two workers: each candidate's fits are independent.
  const std::vector<Effect> todo = o.candidates;
  std::vector<Evaluated> evaluated =
      ParallelMap<Evaluated>(static_cast<int>(todo.size()), kWorkers, [&](int i) {
        progress_from_worker(std::string("candidate ") + ToString(todo[i]) + " (" + std::to_string(i + 1) + "/" +
                             std::to_string(todo.size()) + ")");
        return evaluate(todo[i]);
      });
  for (Evaluated& ev : evaluated) {
    rep.candidates.push_back(ev.c);
    if (ev.c.applicable) cache[ev.c.effect] = std::move(ev);
  }
  // An effect explains part of the misfit when its in-sample likelihood ratio
  // says it is there, its held-out score says the gain carries to withheld
  // flights, and the gain is a share of the misfit worth naming. The gap
  // against the reference is not a gate: it is noisier than the paired comparison.
  // Held out and in sample: per-flight parameters refitted on a withheld
  // flight can absorb what globals fitted without it miss (per-flight winds can
  // show a large held-out gain with almost no in-sample gain); that is not an
  // explanation.
  const double gain_needed = o.min_gain_share * rep.before.per_step;
  const double score_needed = ScoreThreshold(o);
  auto passes_held_out = [&](const Candidate& c) {
    return c.cross_validated && c.score >= score_needed && c.cv_gain >= gain_needed;
  };
  const int n_candidates = static_cast<int>(o.candidates.size());
  auto passes_in_sample = [&](const Candidate& c) {
    return c.in_sample_gain >= gain_needed &&
           c.lr_statistic >= LikelihoodRatioThreshold(o, n_candidates, c.added_parameters);
  };
  auto passes_tests = [&](const Candidate& c) {
    if (!c.applicable || !c.implausible.empty() || !(c.cv_gain > 0)) return false;
    // One or two flights: no cross-validation, so a larger in-sample gain is asked for.
    if (!c.cross_validated) return c.cv_gain >= 3.0 * gain_needed;
    return passes_held_out(c) && passes_in_sample(c);
  };
  auto passes = [&](const Candidate& c) { return passes_tests(c) && c.not_identifiable.empty(); };
  // Ranked: the candidates that pass first, by the misfit they remove (a large
  // gain that varies over the climb explains more than a small steady one),
  // then the others by score (by gain when not cross-validated).
  auto ranks_before = [&](const Candidate& a, const Candidate& b) {
    if (a.applicable != b.applicable) return a.applicable;
    const bool pa = passes(a), pb = passes(b);
    if (pa != pb) return pa;
    if (pa || !a.cross_validated) return a.cv_gain > b.cv_gain;
    return a.score > b.score;
  };
  std::stable_sort(rep.candidates.begin(), rep.candidates.end(), ranks_before);
  for (const Candidate& c : rep.candidates)
    if (passes_tests(c) && !c.not_identifiable.empty()) {
      rep.unidentified.push_back(c.effect);
      rep.notes.push_back(c.effect + " passes the misfit tests (gain " + Fmt(c.cv_gain) +
                          " per step held out) but is not named: " + c.not_identifiable +
                          ". Something of its kind is in these flights (a per-flight error of the energy balance)");
    }
  SeparateTheBestTwo(
      [&](const std::string& effect) -> const HeldOutMisfit& { return cache.at(effect).held; }, score_needed, passes,
      &rep);
  EffectSet chosen;
  const bool measurable = std::isfinite(rep.gap_se) || ref_misfits.empty();
  if (!rep.candidates.empty() && measurable && passes(rep.candidates.front())) {
    Effect e;
    FromString(rep.candidates.front().effect, &e);
    chosen.push_back(e);
    // Greedy: the next effect given the ones chosen; the combinations of a step
    // two at a time (independent fits), the chosen set's fits reused.
    SetFit current = cache.at(ToString(chosen)).full;
    HeldOutMisfit current_held = cache.at(ToString(chosen)).held;
    auto combine = [&](const EffectSet& s, const SetFit& cur, const HeldOutMisfit& cur_held,
                       const EffectSet& prev) {
      Evaluated ev;
      ev.full = d.FitAll(s);
      Scored sc = d.Score(s, prev, cur_held, ev.full, cur);
      ev.held = std::move(sc.held);
      Candidate& cc = ev.c;
      cc.effect = ToString(s);
      cc.cv_gain = sc.gain;
      cc.cv_gain_se = sc.se;
      SetInSample(cur, ev.full, AddedParameters(s, prev, flights), &cc);
      cc.score = sc.score;
      cc.cross_validated = sc.cross_validated;
      cc.fit = ev.full.summary;
      cc.gap_after = ev.full.summary.misfit.per_step - rep.reference.per_step;
      cc.cd0_shift = ev.full.summary.cd0 - base.summary.cd0;
      cc.e_shift = ev.full.summary.e - base.summary.e;
      MarkImplausible(&cc);
      return ev;
    };
    while (static_cast<int>(chosen.size()) < o.max_effects) {
      std::vector<EffectSet> sets;
      for (const Candidate& c : rep.candidates) {
        Effect ce;
        if (!c.applicable || !FromString(c.effect, &ce) || Contains(chosen, ce)) continue;
        EffectSet s = chosen;
        s.push_back(ce);
        sets.push_back(s);
      }
      const std::vector<Evaluated> results =
          ParallelMap<Evaluated>(static_cast<int>(sets.size()), kWorkers, [&](int i) {
            progress_from_worker("combination " + ToString(sets[i]));
            return combine(sets[i], current, current_held, chosen);
          });
      const Evaluated* best = nullptr;
      for (const Evaluated& ev : results) {  // in candidate order, as before
        const Candidate& cc = ev.c;
        rep.combination.push_back(cc);
        if (passes(cc) && (!best || cc.cv_gain > best->c.cv_gain)) best = &ev;
      }
      if (!best) break;
      chosen.push_back(ParseEffects(best->c.effect.substr(best->c.effect.rfind('+') + 1)).front());
      current = best->full;
      current_held = best->held;
    }
    rep.after = current.summary.misfit;
    rep.after_fit = current.summary;
    rep.steps_after = current.misfits;
  } else {
    rep.after = rep.before;
    rep.after_fit = base.summary;
    rep.steps_after = base.misfits;
  }
  // Effects without a mark on the residuals (a thrust level) can still show in
  // the polar: with no verdict from the misfit, a C_D0 outside every published
  // clean value is the evidence left, checked against the candidates' fits.
  rep.reference_polar = CheckAgainstPublishedPolars(ac, flights, base_options, o, base, rep.candidates);
  if (!chosen.empty()) {
    rep.verdict_basis = "misfit";
  } else if (!rep.reference_polar.candidate.empty()) {
    Effect e;
    FromString(rep.reference_polar.candidate, &e);
    chosen.push_back(e);
    const Evaluated& ev = cache.at(rep.reference_polar.candidate);
    rep.after = ev.full.summary.misfit;
    rep.after_fit = ev.full.summary;
    rep.steps_after = ev.full.misfits;
    rep.verdict_basis = "reference polar";
  }
  if (rep.reference_polar.applied) rep.notes.push_back("reference polar: " + rep.reference_polar.note);
  rep.steps_before = base.misfits;
  rep.steps_reference = ref_misfits;
  rep.score_threshold = score_needed;
  // One or two flights: scored in sample, against three times the share (see `passes`).
  rep.gain_threshold = (flights.size() >= kMinCrossValidationFlights ? 1.0 : 3.0) * o.min_gain_share * rep.before.per_step;
  for (Effect e : chosen) rep.verdict.push_back(ToString(e));
  if (rep.verdict.empty()) rep.verdict.push_back("none");
  rep.gap_after = rep.after.per_step - rep.reference.per_step;
  rep.shrink = rep.gap_before > 0 ? 1.0 - std::max(0.0, rep.gap_after) / rep.gap_before : 0.0;
  if (ref_misfits.empty()) {
    // said above
  } else if (!std::isfinite(rep.gap_se))
    rep.notes.push_back("too few steps (" + std::to_string(base_misfits.size()) +
                        ") to measure the noise of the gap: no effect can be diagnosed");
  else if (!rep.gap_significant && rep.verdict_basis != "misfit" && !rep.unidentified.empty())
    rep.notes.push_back("the gap against the reference is within its noise; no effect is named, but the candidate(s) "
                        "above that are not identifiable improve the held-out fit");
  else if (!rep.gap_significant && rep.verdict_basis != "misfit")
    rep.notes.push_back("the misfit is within the reference level's noise and no effect improves the held-out fit: "
                        "the residuals are consistent with the base model");
  else if (!rep.gap_significant)
    rep.notes.push_back("the gap against the reference is within its noise, but the effect(s) improve the held-out "
                        "fit of these flights");
  if (flights.size() < kMinCrossValidationFlights)
    rep.notes.push_back("fewer than 3 flights: candidates are scored in sample with a BIC penalty, not cross-validated");
  for (Candidate& c : rep.candidates) {
    if (!c.applicable || Contains(chosen, ParseEffects(c.effect).front())) continue;
    if (passes_held_out(c) && !passes_in_sample(c))
      c.note += std::string(c.note.empty() ? "" : "; ") + "improves the held-out fit (gain " + Fmt(c.cv_gain) +
                " per step) but not the fit of all flights (" + Fmt(c.in_sample_gain) + " per step, likelihood ratio " +
                Fmt(c.lr_statistic, 1) + " for " + std::to_string(c.added_parameters) + " parameter(s), bound " +
                Fmt(LikelihoodRatioThreshold(o, n_candidates, c.added_parameters), 1) +
                "): its per-flight parameters absorb what globals fitted without a flight miss; not counted";
    const bool no_mark = c.cross_validated ? std::fabs(c.score) < 2.0 : std::fabs(c.cv_gain) < 0.01 * rep.before.per_step;
    if (!no_mark) continue;
    // The effect leaves no mark on the residuals of these data: not identifiable from them.
    const std::string why = c.effect == "wind" ? " (without airspeed a wind trades off against the flight's mass and C_D0)"
                            : c.effect == "derate" || c.effect == "thrust" || c.effect == "fuelburn"
                                ? " (it trades off against C_D0 and mass)"
                                : "";
    c.note += std::string(c.note.empty() ? "" : "; ") + "no mark on the residuals: not identifiable from these data" + why;
    if (c.note.find("moves against") != std::string::npos)
      rep.notes.push_back(c.effect + ": no mark on the residuals, but its parameter " +
                          c.note.substr(c.note.find("moves against")));
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace ste::gap
