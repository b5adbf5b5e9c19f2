#include "ste/gap/report.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "internal/json_output.h"
#include "internal/text.h"

namespace ste::gap {
namespace {

using nlohmann::json;
using internal::ToValidUtf8;  // every text from input goes through it into JSON

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Each note as {"code", "message", "subject"}.
json NotesJson(const std::vector<Note>& notes) {
  json out = json::array();
  for (const Note& n : notes)
    out.push_back({{"code", ToString(n.code)}, {"message", ToValidUtf8(n.message)}, {"subject", ToValidUtf8(n.subject)}});
  return out;
}

json MeasureJson(const GapMeasure& g) {
  json j;
  j["per_step"] = Num(g.per_step);
  for (int c = 0; c < kNumChannels; ++c) j["channels"][ChannelName(c)] = Num(g.channel[c]);
  j["steps"] = g.steps;
  json pf = json::array();
  for (double v : g.per_flight) pf.push_back(Num(v));
  j["per_flight"] = pf;
  return j;
}

json FitJson(const FitSummary& f) {
  json j;
  j["cd0"] = Num(f.cd0);
  j["e"] = Num(f.e);
  j["misfit_per_step"] = Num(f.misfit.per_step);
  j["converged"] = f.converged;
  j["parameters"] = json::object();
  for (const auto& [k, v] : f.parameters) j["parameters"][k] = Num(v);
  j["lag_stream"] = f.lag.steps != 0 ? ToString(f.lag.stream) : "";
  j["flaps_at_acceleration"] = f.flaps_at_acceleration;
  j["parameter_range"] = json::object();
  for (const auto& [k, lh] : f.parameter_range) j["parameter_range"][k] = {Num(lh.first), Num(lh.second)};
  return j;
}

json CandidateJson(const Candidate& c) {
  json j;
  j["effect"] = c.effect;
  j["applicable"] = c.applicable;
  j["score"] = Num(c.score);
  j["cv_gain"] = Num(c.cv_gain);
  j["cv_gain_se"] = Num(c.cv_gain_se);
  j["in_sample_gain"] = Num(c.in_sample_gain);
  j["lr_statistic"] = Num(c.lr_statistic);
  j["added_parameters"] = c.added_parameters;
  j["cross_validated"] = c.cross_validated;
  j["gap_after"] = Num(c.gap_after);
  j["cd0_shift"] = Num(c.cd0_shift);
  j["e_shift"] = Num(c.e_shift);
  j["fit"] = FitJson(c.fit);
  j["note"] = ToValidUtf8(c.note);
  j["implausible"] = c.implausible;
  j["base_refit_gain"] = Num(c.base_refit_gain);
  j["not_identifiable"] = ToValidUtf8(c.not_identifiable);
  return j;
}

json WindCheckJson(const WindCheck& c) {
  return {{"file", ToValidUtf8(c.file)},
          {"steps", c.steps},
          {"w0_mps", Num(c.w0_mps)},
          {"w1_mps", Num(c.w1_mps)},
          {"w0_sd_mps", Num(c.w0_sd_mps)},
          {"w1_sd_mps", Num(c.w1_sd_mps)},
          {"fitted_mean_mps", Num(c.fitted_mean_mps)},
          {"fitted_mean_sd_mps", Num(c.fitted_mean_sd_mps)},
          {"measured_mean_mps", Num(c.measured_mean_mps)},
          {"measured_sd_mps", Num(c.measured_sd_mps)},
          {"mean_diff_mps", Num(c.mean_diff_mps)},
          {"rms_diff_mps", Num(c.rms_diff_mps)},
          {"zero_wind_rms_mps", Num(c.zero_wind_rms_mps)},
          {"prior_sd_mps", Num(c.prior_sd_mps)},
          {"cd0", Num(c.cd0)},
          {"e", Num(c.e)},
          {"converged", c.converged},
          {"note", ToValidUtf8(c.note)}};
}

std::string F(double v, int d = 3) {
  if (!std::isfinite(v)) return "—";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

}  // namespace

std::string GapJson(const GapReport& r) {
  json j;
  j["typecode"] = ToValidUtf8(r.typecode);
  j["flights"] = r.flights;
  j["steps"] = r.steps;
  j["files"] = ToValidUtf8(r.flight_names);
  j["gap"]["before"] = Num(r.gap_before);
  j["gap"]["after"] = Num(r.gap_after);
  j["gap"]["reference"] = Num(r.reference.per_step);
  j["gap"]["se"] = Num(r.gap_se);
  j["gap"]["reference_simulated"] = Num(r.reference_simulated.per_step);
  for (int c = 0; c < kNumChannels; ++c) j["gap"]["noise_ratio"][ChannelName(c)] = Num(r.noise_ratio[c]);
  j["gap"]["significant"] = r.gap_significant;
  j["misfit"]["before"] = MeasureJson(r.before);
  j["misfit"]["after"] = MeasureJson(r.after);
  j["misfit"]["reference"] = MeasureJson(r.reference);
  j["verdict"]["effects"] = r.verdict;
  j["verdict"]["basis"] = ToString(r.verdict_basis);
  const ReferencePolarCheck& rp = r.reference_polar;
  json gains = json::object();
  for (const auto& [effect, gain] : rp.posterior_gains) gains[effect] = Num(gain);
  j["verdict"]["reference_polar"] = {{"posterior_gains", gains},{"applied", rp.applied},
                                     {"published_low", kPublishedCleanCd0Low},
                                     {"published_median", kPublishedCleanCd0Median},
                                     {"published_high", kPublishedCleanCd0High},
                                     {"published_mean", kPublishedCleanCd0Mean},
                                     {"published_sd", kPublishedCleanCd0Sd},
                                     {"posterior_gain", Num(rp.posterior_gain)},
                                     {"base_cd0_with_reference", Num(rp.base_cd0_with_reference)},
                                     {"candidate_cd0_with_reference", Num(rp.candidate_cd0_with_reference)},
                                     {"base_cd0", Num(rp.base_cd0)},
                                     {"candidate", rp.candidate},
                                     {"runner_up", rp.runner_up},
                                     {"separated", rp.separated},
                                     {"family", rp.family},
                                     {"separated_by", rp.separated_by},
                                     {"candidate_cd0", Num(rp.candidate_cd0)},
                                     {"shrink", Num(rp.shrink)},
                                     {"mass_shift", Num(rp.mass_shift)},
                                     {"note", ToValidUtf8(rp.note)}};
  const Separation& sep = r.separation;
  j["verdict"]["separation"] = {{"first", sep.first},
                                {"second", sep.second},
                                {"paired_gain", Num(sep.paired.gain)},
                                {"paired_se", Num(sep.paired.se)},
                                {"paired_score", Num(sep.paired.score)},
                                {"pairs", sep.paired.pairs},
                                {"separated", sep.separated},
                                {"family", sep.family},
                                {"separated_by", sep.separated_by}};
  j["verdict"]["unidentified"] = json::array();
  for (const EffectSet& u : r.unidentified) j["verdict"]["unidentified"].push_back(ToString(u));
  j["verdict"]["shrink"] = Num(r.shrink);
  j["verdict"]["notes"] = NotesJson(r.notes);
  j["verdict"]["score_threshold"] = Num(r.score_threshold);
  j["verdict"]["gain_threshold"] = Num(r.gain_threshold);
  json where = json::array();
  for (const WhereEntry& w : r.where)
    where.push_back({{"dimension", w.dimension}, {"range", ToValidUtf8(w.range)}, {"steps", w.steps}, {"step_share", Num(w.step_share)},
                     {"share", Num(w.share)}, {"excess_per_step", Num(w.excess_per_step)}});
  j["where"] = where;
  json cands = json::array();
  for (const Candidate& c : r.candidates) cands.push_back(CandidateJson(c));
  j["candidates"] = cands;
  json comb = json::array();
  for (const Candidate& c : r.combination) comb.push_back(CandidateJson(c));
  j["combinations"] = comb;
  j["base"] = FitJson(r.base);
  j["after_fit"] = FitJson(r.after_fit);
  json wc = json::array();
  for (const WindCheck& c : r.wind_checks) wc.push_back(WindCheckJson(c));
  j["wind_check"] = wc;
  j["seconds"] = Num(r.seconds);
  return internal::VersionedJson(j, 2);
}

std::string GapMarkdown(const GapReport& r, const std::vector<std::string>& plots) {
  std::ostringstream s;
  auto link = [&](const char* name, const char* alt) {
    for (const std::string& p : plots) {
      const std::string base = p.substr(p.find_last_of('/') == std::string::npos ? 0 : p.find_last_of('/') + 1);
      if (base == name) s << "![" << alt << "](" << base << ")\n\n";
    }
  };
  s << "# Sim-to-real gap: " << r.typecode << ", " << r.flights << " flight(s), " << r.steps << " steps\n\n";
  s << "Misfit per step (sum of squared whitened residuals at the MAP point): data " << F(r.before.per_step)
    << ", flights simulated from the fitted model " << F(r.reference.per_step) << ". Gap " << F(r.gap_before)
    << " +- " << F(r.gap_se)
    << (r.gap_significant ? " (significant)" : " (not significant)") << ".";
  if (std::isfinite(r.reference_simulated.per_step)) {
    s << " The reference is the simulated flights' " << F(r.reference_simulated.per_step)
      << " scaled per channel to the data's own short-range noise (variance ratio";
    for (int c = 0; c < kNumChannels; ++c) s << (c ? ", " : " ") << ChannelName(c) << " " << F(r.noise_ratio[c], 2);
    s << ").";
  }
  s << "\n\n";
  s << "**Verdict:** ";
  for (size_t i = 0; i < r.verdict.size(); ++i) s << (i ? ", " : "") << "`" << r.verdict[i] << "`";
  s << "; gap after " << F(r.gap_after) << ", shrink " << F(100 * r.shrink, 0) << " %";
  if (r.verdict_basis == VerdictBasis::kReferencePolar)
    s << " (named on the reference polar: with the published prior on C_D0, C_D0 "
      << F(r.reference_polar.base_cd0_with_reference, 4) << " -> " << F(r.reference_polar.candidate_cd0_with_reference, 4)
      << ", " << F(100 * r.reference_polar.shrink, 0) << " % of its distance to the published median closed)";
  s << ".\n\n";
  if (!r.separation.second.empty() && r.separation.separated)
    s << "`" << r.separation.first << "` is named over the runner-up `" << r.separation.second
      << "` by a paired held-out score of " << F(r.separation.paired.score, 1) << " (gain " << F(r.separation.paired.gain)
      << " per step over " << r.separation.paired.pairs << " withheld blocks).\n\n";
  for (const Note& n : r.notes) s << "- " << n.message << "\n";
  s << "\nBase fit: C_D0 " << F(r.base.cd0, 4) << ", e " << F(r.base.e) << ".\n\n";
  link("misfit_altitude.png", "misfit per step along altitude: data before and after the verdict, reference");
  s << "## Where the gap lies\n\nGroups holding more of the excess misfit than of the steps, most concentrated first.\n\n";
  s << "| dimension | range | steps | share of steps | share of gap |\n|---|---|---|---|---|\n";
  int shown = 0;
  for (const WhereEntry& w : r.where) {
    if (shown++ == 15) break;
    s << "| " << w.dimension << " | " << w.range << " | " << w.steps << " | " << F(100 * w.step_share, 0) << " % | "
      << F(100 * w.share, 0) << " % |\n";
  }
  // After the table, never between its rows (a line inside it would end the table).
  s << "\n";
  link("where.png", "share of the gap by group");
  s << "\n## Candidate effects\n\nScore: cross-validated gain in misfit per step over the base model, in units of its "
       "standard error over paired 30-step blocks of the held-out flights. A candidate passes with a score of at least "
    << F(r.score_threshold, 2) << " (one-sided), a gain of at least " << F(r.gain_threshold)
    << " per step held out and in sample, and an in-sample likelihood ratio (the drop of the sum of squared "
       "residuals) above the chi-square bound for the parameters it adds (Bonferroni over the candidates). "
       "Candidates that pass come first, by gain; the others follow by score.\n\n";
  link("candidates.png", "score and gain per candidate effect");
  s << "| effect | score | gain per step | gap after | C_D0 shift | e shift | fitted | note |\n"
       "|---|---|---|---|---|---|---|---|\n";
  for (const Candidate& c : r.candidates) {
    std::string params;
    for (const auto& [k, v] : c.fit.parameters) params += (params.empty() ? "" : ", ") + k + " " + F(v);
    s << "| " << c.effect << " | " << (c.applicable ? (c.cross_validated ? F(c.score, 1) : "in sample") : "n/a")
      << " | " << (c.applicable ? F(c.cv_gain) : "—") << " | " << (c.applicable ? F(c.gap_after) : "—") << " | "
      << (c.applicable ? F(c.cd0_shift, 4) : "—") << " | " << (c.applicable ? F(c.e_shift) : "—") << " | " << params
      << " | " << c.note << " |\n";
  }
  if (!r.combination.empty()) {
    s << "\n## Greedy combinations\n\n| effects | score | gain per step over the previous set | gap after |\n"
         "|---|---|---|---|\n";
    for (const Candidate& c : r.combination)
      s << "| " << c.effect << " | " << (c.cross_validated ? F(c.score, 1) : "in sample") << " | " << F(c.cv_gain)
        << " | " << F(c.gap_after) << " |\n";
  }
  if (!r.wind_checks.empty()) {
    s << "\n## Wind check against measured airspeed\n\nThe wind effect fitted on the groundspeed-only view of each "
         "flight that carries TAS (the TAS column dropped), compared step by step with the measured along-path wind "
         "sqrt(gs^2 + vs^2) - TAS.\n\n";
    s << "| flight | steps | fitted w0, w1 [m/s] | fitted mean (± sd) | measured mean (sd over steps) | "
         "fitted - measured: mean, RMS | no-wind RMS |\n|---|---|---|---|---|---|---|\n";
    for (const WindCheck& c : r.wind_checks)
      s << "| " << c.file << " | " << c.steps << " | " << F(c.w0_mps, 2) << ", " << F(c.w1_mps, 2) << " | "
        << F(c.fitted_mean_mps, 2) << " ± " << F(c.fitted_mean_sd_mps, 2) << " | " << F(c.measured_mean_mps, 2) << " ("
        << F(c.measured_sd_mps, 2) << ") | " << F(c.mean_diff_mps, 2) << ", " << F(c.rms_diff_mps, 2) << " | "
        << F(c.zero_wind_rms_mps, 2) << " |" << (c.note.empty() ? "" : " " + c.note) << "\n";
  }
  return ToValidUtf8(s.str());  // file names and notes quote inputs
}

std::string HoldoutJson(const HoldoutResult& h) {
  json j;
  j["typecode"] = ToValidUtf8(h.typecode);
  j["flights"] = h.flights;
  j["gap_before"] = Num(h.gap_before);
  j["gap_after"] = Num(h.gap_after);
  j["shrink"] = Num(h.shrink);
  j["shrink_se"] = Num(h.shrink_se);
  j["gain"] = Num(h.gain);
  j["gain_se"] = Num(h.gain_se);
  j["notes"] = NotesJson(h.notes);
  json folds = json::array();
  for (const HoldoutFold& f : h.folds)
    folds.push_back({{"train", ToValidUtf8(f.train)}, {"test", ToValidUtf8(f.test)}, {"verdict", f.verdict}, {"cd0", Num(f.cd0)}, {"e", Num(f.e)},
                     {"cd0_after", Num(f.cd0_after)}, {"e_after", Num(f.e_after)}, {"reference", Num(f.reference)},
                     {"cross_validated", f.cross_validated}});
  j["folds"] = folds;
  json w = json::array();
  for (const HoldoutFlight& f : h.withheld)
    w.push_back({{"file", ToValidUtf8(f.file)}, {"fold", f.fold}, {"steps", f.steps}, {"misfit_before", Num(f.misfit_before)},
                 {"misfit_after", Num(f.misfit_after)}, {"gap_before", Num(f.gap_before)}, {"gap_after", Num(f.gap_after)}});
  j["withheld"] = w;
  j["seconds"] = Num(h.seconds);
  return internal::VersionedJson(j, 2);
}

std::string HoldoutMarkdown(const HoldoutResult& h) {
  std::ostringstream s;
  s << "\n## Held-out check\n\nEffects selected and fitted on the training flights; on each withheld flight the "
       "base model and the base model with those effects fitted with the training C_D0, e and shared effect "
       "parameters held fixed; gap = withheld misfit per step - training reference. "
    << h.folds.size() << " fold(s), " << h.flights << " flights, " << F(h.seconds, 0) << " s.\n\n";
  s << "**Withheld gap** " << F(h.gap_before) << " -> " << F(h.gap_after) << ", shrink " << F(100 * h.shrink, 0)
    << " % ± " << F(100 * h.shrink_se, 0) << " % (jackknife over flights); misfit gain per step " << F(h.gain)
    << " ± " << F(h.gain_se) << ".\n\n";
  for (const Note& n : h.notes) s << "- " << n.message << "\n";
  s << "\n| fold | training verdict | training C_D0, e | reference | withheld flight | gap before | gap after |\n"
       "|---|---|---|---|---|---|---|\n";
  for (const HoldoutFlight& w : h.withheld) {
    const HoldoutFold& f = h.folds[w.fold];
    std::string v;
    for (const auto& e : f.verdict) v += (v.empty() ? "" : ", ") + e;
    s << "| " << w.fold + 1 << " | " << v << " | " << F(f.cd0, 4) << ", " << F(f.e) << " | " << F(f.reference) << " | "
      << w.file << " | " << F(w.gap_before) << " | " << F(w.gap_after) << " |\n";
  }
  return ToValidUtf8(s.str());  // file names and notes quote inputs
}

}  // namespace ste::gap
