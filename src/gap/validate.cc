#include "ste/gap/validate.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>

#include "ste/diagnostics/diagnostics.h"
#include "internal/json_output.h"
#include "ste/sim/effect_counterparts.h"
#include "ste/sim/simulator.h"

namespace ste::gap {
namespace {

// Standard error of the mean misfit difference between a set and its twin,
// from paired blocks: each flight's steps in both sets split into the same
// number of blocks of about 30 steps (a block of one set covers the same part
// of the climb as its partner), one difference of block means per pair. The
// twin shares the observation noise, so the pairs cancel most of it.
double PairedBlockSe(const std::vector<StepMisfit>& a, const std::vector<StepMisfit>& b) {
  std::map<int, std::vector<double>> fa, fb;
  for (const auto& s : a) fa[s.flight].push_back(s.total());
  for (const auto& s : b) fb[s.flight].push_back(s.total());
  auto block_mean = [](const std::vector<double>& v, int k, int nb) {
    const size_t lo = v.size() * k / nb, hi = v.size() * (k + 1) / nb;
    double sum = 0;
    for (size_t i = lo; i < hi; ++i) sum += v[i];
    return hi > lo ? sum / (hi - lo) : 0.0;
  };
  std::vector<double> d;
  for (const auto& [f, va] : fa) {
    const auto it = fb.find(f);
    if (it == fb.end()) continue;
    const int nb = std::max<int>(1, static_cast<int>(std::min(va.size(), it->second.size())) / 30);
    for (int k = 0; k < nb; ++k) d.push_back(block_mean(va, k, nb) - block_mean(it->second, k, nb));
  }
  return MeanAndStandardError(d).second;
}

// Median (numpy's linear interpolation between the middle two); NaN when empty.
double Median(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  return diagnostics::Quantile(Eigen::Map<const Eigen::MatrixXd>(v.data(), static_cast<Eigen::Index>(v.size()), 1), 0.5);
}

}  // namespace

ValidationResult RunValidation(const ValidateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ValidationResult res;
  std::mt19937_64 rng(o.seed);
  int index = 0;
  const int total = static_cast<int>(o.effects.size()) * o.sets_per_effect;
  for (const std::string& effect : o.effects)
    for (int s = 0; s < o.sets_per_effect; ++s, ++index) {
      const auto t_case = std::chrono::steady_clock::now();
      ValidationCase c;
      c.type = o.types[index % o.types.size()];
      c.truth = effect;
      if (Effect e; FromString(effect, &e)) c.truth_effects = {e};
      const auto ac = aircraft::AircraftDatabase::Builtin().Find(c.type);
      sim::FleetOptions fo;
      fo.typecode = c.type;
      fo.n_flights = o.flights_per_set;
      fo.seed = rng();
      c.magnitude = sim::DrawEffectMagnitude(effect, rng, &fo.base.effects);  // "none": no effect
      if (o.gap.progress) o.gap.progress("validation set " + std::to_string(index + 1) + "/" + std::to_string(total) +
                                         ": " + c.type + ", " + c.magnitude);
      std::vector<trajectory::FlightSeries> flights;
      for (const auto& f : sim::SimulateFleet(ac, fo)) {
        trajectory::FlightSeries fs = trajectory::Preprocess(f.observed, o.gap.preprocess);
        fs.file = c.type + "_" + std::to_string(flights.size());
        flights.push_back(std::move(fs));
        c.true_cd0 = f.truth.cd0.back();  // clean C_D0 above the flap altitude
      }
      model::ModelOptions mo;
      mo.fuel_burn = false;  // like the simulator without the fuel effect: constant mass
      std::vector<StepMisfit> twin_misfits;
      double twin_per_step = NAN;
      if (!c.truth_effects.empty()) {
        sim::FleetOptions twin = fo;
        twin.base.effects = sim::Effects{};
        std::vector<trajectory::FlightSeries> twin_flights;
        for (const auto& f : sim::SimulateFleet(ac, twin)) {
          twin_flights.push_back(trajectory::Preprocess(f.observed, o.gap.preprocess));
          twin_flights.back().file = c.type + "_twin_" + std::to_string(twin_flights.size());
        }
        const SetFit twin_fit = FitSet(ac, twin_flights, mo, {}, FitStart{}, true);
        twin_misfits = twin_fit.misfits;
        twin_per_step = twin_fit.summary.misfit.per_step;
      }
      GapOptions go = o.gap;
      go.progress = nullptr;
      go.seed = rng();
      const GapReport r = Diagnose(ac, flights, mo, go);
      c.verdict = r.verdict;
      c.chosen = r.chosen;
      c.gap_significant = r.gap_significant;
      c.gap_before = r.gap_before;
      c.gap_after = r.gap_after;
      c.shrink = r.shrink;
      c.cd0_before = r.base.cd0;
      c.cd0_after = c.cd0_before;
      for (const Candidate& k : r.candidates) {
        if (!r.chosen.empty() && k.effects == EffectSet{r.chosen.front()}) c.cd0_after = k.fit.cd0;
        if (k.applicable) c.candidates.push_back({k.effect, k.score, k.cv_gain, k.in_sample_gain, k.lr_statistic, k.added_parameters});
      }
      c.score_threshold = r.score_threshold;
      c.gain_threshold = r.gain_threshold;
      if (!c.truth_effects.empty()) {
        c.mark = r.before.per_step - twin_per_step;
        c.twin_misfit = twin_per_step;
        c.mark_se = PairedBlockSe(r.steps_before, twin_misfits);
        c.leaves_mark = c.mark > o.gap.min_gap_se * c.mark_se && c.mark > o.gap.min_gap_share * twin_per_step;
      }
      c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_case).count();
      res.confusion[c.truth][c.verdict.front()]++;
      res.cases.push_back(c);
    }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::pair<int, int> MarkedAccuracy(const ValidationResult& r) {
  int ok = 0, n = 0;
  for (const auto& c : r.cases)
    if (c.truth_effects.empty() || c.leaves_mark) {
      ++n;
      ok += c.correct();
    }
  return {ok, n};
}

std::pair<double, int> FoundShrink(const ValidationResult& r) {
  std::vector<double> v;
  for (const auto& c : r.cases)
    if (!c.truth_effects.empty() && c.correct() && c.gap_before > 0)
      v.push_back(c.shrink);
  return {Median(v), static_cast<int>(v.size())};
}

std::string ValidationJson(const ValidationResult& r) {
  nlohmann::json j;
  j["seconds"] = r.seconds;
  j["confusion"] = r.confusion;
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& c : r.cases) {
    nlohmann::json cands = nlohmann::json::array();
    for (const auto& k : c.candidates)
      cands.push_back({{"effect", k.effect}, {"score", k.score}, {"cv_gain", k.cv_gain}, {"in_sample_gain", k.in_sample_gain},
                       {"lr_statistic", k.lr_statistic}, {"added_parameters", k.added_parameters}});
    cases.push_back({{"type", c.type}, {"truth", c.truth}, {"magnitude", c.magnitude}, {"verdict", c.verdict},
                     {"gap_significant", c.gap_significant}, {"gap_before", c.gap_before},
                     {"gap_after", c.gap_after}, {"shrink", c.shrink}, {"true_cd0", c.true_cd0},
                     {"cd0_before", c.cd0_before}, {"cd0_after", c.cd0_after}, {"mark", c.mark},
                     {"mark_se", c.mark_se}, {"twin_misfit", c.twin_misfit}, {"leaves_mark", c.leaves_mark},
                     {"candidates", cands}, {"score_threshold", c.score_threshold},
                     {"gain_threshold", c.gain_threshold}, {"seconds", c.seconds}});
  }
  j["cases"] = cases;
  const auto [ok, n] = MarkedAccuracy(r);
  j["marked_top1"] = {{"correct", ok}, {"total", n}};
  const auto [shrink, found] = FoundShrink(r);
  j["found_shrink"] = {{"median", std::isfinite(shrink) ? nlohmann::json(shrink) : nlohmann::json(nullptr)},
                       {"sets", found}};
  return internal::VersionedJson(j, 2);
}

std::string ValidationMarkdown(const ValidationResult& r) {
  std::ostringstream s;
  std::vector<std::string> verdicts;
  for (const auto& [truth, row] : r.confusion)
    for (const auto& [v, n] : row)
      if (std::find(verdicts.begin(), verdicts.end(), v) == verdicts.end()) verdicts.push_back(v);
  std::sort(verdicts.begin(), verdicts.end());
  s << "Confusion matrix (rows: simulated effect, columns: top-1 diagnosis), " << r.cases.size() << " flight sets, "
    << static_cast<int>(r.seconds) << " s.\n\n| truth |";
  for (const auto& v : verdicts) s << " " << v << " |";
  s << " correct | leaves a mark | correct where marked | median shrink | median C_D0 error before -> after |\n|---|";
  for (size_t i = 0; i < verdicts.size() + 5; ++i) s << "---|";
  s << "\n";
  for (const auto& [truth, row] : r.confusion) {
    s << "| " << truth << " |";
    int n = 0, ok = 0;
    for (const auto& v : verdicts) {
      const auto it = row.find(v);
      const int k = it == row.end() ? 0 : it->second;
      s << " " << k << " |";
      n += k;
      if (v == truth) ok += k;
    }
    std::vector<double> shrink, before, after;
    int marked = 0, marked_ok = 0;
    bool effect_free = false;  // the cases of this row simulate no effect
    for (const auto& c : r.cases)
      if (c.truth == truth) {
        effect_free = c.truth_effects.empty();
        const bool m = c.leaves_mark || c.truth_effects.empty();
        marked += m;
        marked_ok += m && c.correct();
        shrink.push_back(c.shrink);
        before.push_back(c.cd0_before / c.true_cd0 - 1);
        after.push_back(c.cd0_after / c.true_cd0 - 1);
      }
    char buf[160];
    std::snprintf(buf, sizeof buf, " %d/%d | %s | %d/%d | %.0f %% | %+.0f %% -> %+.0f %% |", ok, n,
                  effect_free ? "—" : (std::to_string(marked) + "/" + std::to_string(n)).c_str(), marked_ok,
                  marked, 100 * Median(shrink), 100 * Median(before), 100 * Median(after));
    s << buf << "\n";
  }
  const auto [ok, n] = MarkedAccuracy(r);
  int unmarked = 0, unmarked_own = 0, unmarked_other = 0;
  for (const auto& c : r.cases)
    if (!c.truth_effects.empty() && !c.leaves_mark) {
      ++unmarked;
      unmarked_own += c.correct();
      unmarked_other += c.names_another();
    }
  const auto [shrink, found] = FoundShrink(r);
  s << "\nTop-1 correct where the effect leaves a mark on the residual (base-model misfit above its effect-free "
       "twin's by the gap margins), `none` sets included: "
    << ok << "/" << n << ". Sets whose effect leaves no mark: " << unmarked << ", of which " << unmarked_own
    << " were given their own effect and " << unmarked_other << " another one.\n";
  char line[200];
  std::snprintf(line, sizeof line,
                "Median shrink once the diagnosed effect is added, over the %d sets whose effect was found and had a "
                "gap to shrink: %.0f %%.\n",
                found, 100 * shrink);
  if (found > 0) s << line;
  return s.str();
}

}  // namespace ste::gap
