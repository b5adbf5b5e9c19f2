#include "ste/gap/report.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace ste::gap {
namespace {

using nlohmann::json;

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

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
  return j;
}

json CandidateJson(const Candidate& c) {
  json j;
  j["effect"] = c.effect;
  j["applicable"] = c.applicable;
  j["score"] = Num(c.score);
  j["cv_gain"] = Num(c.cv_gain);
  j["cv_gain_se"] = Num(c.cv_gain_se);
  j["cross_validated"] = c.cross_validated;
  j["gap_after"] = Num(c.gap_after);
  j["cd0_shift"] = Num(c.cd0_shift);
  j["e_shift"] = Num(c.e_shift);
  j["fit"] = FitJson(c.fit);
  j["note"] = c.note;
  return j;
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
  j["typecode"] = r.typecode;
  j["flights"] = r.flights;
  j["steps"] = r.steps;
  j["files"] = r.flight_names;
  j["gap"]["before"] = Num(r.gap_before);
  j["gap"]["after"] = Num(r.gap_after);
  j["gap"]["reference"] = Num(r.reference.per_step);
  j["gap"]["se"] = Num(r.gap_se);
  j["gap"]["significant"] = r.gap_significant;
  j["misfit"]["before"] = MeasureJson(r.before);
  j["misfit"]["after"] = MeasureJson(r.after);
  j["misfit"]["reference"] = MeasureJson(r.reference);
  j["verdict"]["effects"] = r.verdict;
  j["verdict"]["shrink"] = Num(r.shrink);
  j["verdict"]["notes"] = r.notes;
  json where = json::array();
  for (const WhereEntry& w : r.where)
    where.push_back({{"dimension", w.dimension}, {"range", w.range}, {"steps", w.steps}, {"step_share", Num(w.step_share)},
                     {"share", Num(w.share)}, {"excess_per_step", Num(w.excess_per_step)}});
  j["where"] = where;
  json cands = json::array();
  for (const Candidate& c : r.candidates) cands.push_back(CandidateJson(c));
  j["candidates"] = cands;
  json comb = json::array();
  for (const Candidate& c : r.combination) comb.push_back(CandidateJson(c));
  j["combinations"] = comb;
  j["base"] = FitJson(r.base);
  j["seconds"] = Num(r.seconds);
  return j.dump(2) + "\n";
}

std::string GapMarkdown(const GapReport& r) {
  std::ostringstream s;
  s << "# Sim-to-real gap: " << r.typecode << ", " << r.flights << " flight(s), " << r.steps << " steps\n\n";
  s << "Misfit per step (sum of squared whitened residuals at the MAP point): data " << F(r.before.per_step)
    << ", flights simulated from the fitted model " << F(r.reference.per_step) << ". Gap " << F(r.gap_before)
    << " +- " << F(r.gap_se)
    << (r.gap_significant ? " (significant)" : " (not significant)") << ".\n\n";
  s << "**Verdict:** ";
  for (size_t i = 0; i < r.verdict.size(); ++i) s << (i ? ", " : "") << "`" << r.verdict[i] << "`";
  s << "; gap after " << F(r.gap_after) << ", shrink " << F(100 * r.shrink, 0) << " %.\n\n";
  for (const auto& n : r.notes) s << "- " << n << "\n";
  s << "\nBase fit: C_D0 " << F(r.base.cd0, 4) << ", e " << F(r.base.e) << ".\n\n";
  s << "## Where the gap lies\n\nGroups holding more of the excess misfit than of the steps, most concentrated first.\n\n";
  s << "| dimension | range | steps | share of steps | share of gap |\n|---|---|---|---|---|\n";
  int shown = 0;
  for (const WhereEntry& w : r.where) {
    if (shown++ == 15) break;
    s << "| " << w.dimension << " | " << w.range << " | " << w.steps << " | " << F(100 * w.step_share, 0) << " % | "
      << F(100 * w.share, 0) << " % |\n";
  }
  s << "\n## Candidate effects\n\nScore: cross-validated gain in misfit per step over the base model, in units of its "
       "standard error over held-out flights.\n\n";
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
  return s.str();
}

}  // namespace ste::gap
