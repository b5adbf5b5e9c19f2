#include "ste/fit/phase_sets.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ste/fit/pipeline.h"

namespace ste::fit {
namespace {

double Contraction(double sd, double prior_sd) {
  return std::isfinite(sd) && prior_sd > 0 ? 1.0 - (sd / prior_sd) * (sd / prior_sd) : NAN;
}

// Contraction of a log-normal level's prior: the Laplace sd of the level over
// its value is the sd of its log.
double LogContraction(double sd, double value, double prior_log_sd) {
  return std::isfinite(sd) && value > 0 ? Contraction(sd / value, prior_log_sd) : NAN;
}

PhaseSetFit Summarise(const model::SteModel& m, const MapResult& r, std::vector<trajectory::FlightPhase> phases) {
  PhaseSetFit s;
  s.phases = std::move(phases);
  s.series = static_cast<int>(m.flights.size());
  s.steps = m.num_steps();
  s.converged = r.converged;
  s.cd0 = r.cd0;
  s.e = r.e;
  s.cd0_sd = r.laplace.cd0_sd;
  s.e_sd = r.e_on_prior_bound ? NAN : r.laplace.e_sd;  // a bound's Laplace sd is not a posterior sd
  s.e_on_prior_bound = r.e_on_prior_bound;
  s.cd0_contraction = Contraction(s.cd0_sd, m.options.cd0_prior_sd);
  s.e_contraction = Contraction(s.e_sd, m.options.EPriorSd());
  s.thrust_factor = r.thrust_factor;
  s.idle_thrust_level = r.idle_thrust_level;
  bool climbs = false, descents = false, mass_known = false;
  for (size_t f = 0; f < m.flights.size(); ++f) {
    const bool idle = model::RegimeOf(m.flights[f]) == model::ThrustRegime::kIdle;
    descents = descents || idle;
    climbs = climbs || !idle;
    mass_known = mass_known || (m.options.use_recorded_mass && std::isfinite(model::RecordedStartMass(m, static_cast<int>(f))));
  }
  if (climbs && m.options.thrust_level.sampled()) {
    s.thrust_factor_sd = r.laplace.thrust_factor_sd;
    s.thrust_factor_contraction = LogContraction(s.thrust_factor_sd, r.thrust_factor, m.options.thrust_level.log_sd);
  }
  if (descents && m.options.idle_thrust.sampled()) {
    s.idle_thrust_level_sd = r.laplace.idle_thrust_level_sd;
    s.idle_thrust_level_contraction =
        LogContraction(s.idle_thrust_level_sd, r.idle_thrust_level, m.options.idle_thrust.log_sd);
  }
  double sum = 0;
  for (double v : r.flight_mass_kg) sum += v;
  s.mean_mass_kg = r.flight_mass_kg.empty() ? NAN : sum / r.flight_mass_kg.size();
  if (!r.converged) s.note = "MAP did not converge: " + r.termination;
  s.mass_identified = climbs || mass_known;  // descents alone measure only the lift-to-drag ratio
  if (r.converged && !s.mass_identified)
    s.note = "a descent alone measures the lift-to-drag ratio: its mass is not identified, and C_D0 and e scale "
             "with it (the priors set them); its mass comes from the climb it is tied to or a recorded mass";
  return s;
}

}  // namespace

std::vector<PhaseSetFit> FitPhaseSets(const TypeFit& tf, const FitRequest& req) {
  std::vector<trajectory::FlightPhase> present;
  for (const trajectory::FlightSeries& f : tf.model.flights)
    if (std::find(present.begin(), present.end(), f.phase) == present.end()) present.push_back(f.phase);
  std::vector<PhaseSetFit> out;
  if (present.size() < 2) return out;
  for (trajectory::FlightPhase phase : req.phases) {
    if (std::find(present.begin(), present.end(), phase) == present.end()) continue;
    std::vector<trajectory::FlightSeries> series;
    for (const trajectory::FlightSeries& f : tf.model.flights)
      if (f.phase == phase) series.push_back(f);
    model::SteModel m = model::BuildSteModel(tf.aircraft, std::move(series), tf.model.options);
    const MapResult r = FitMap(m, req.map);
    out.push_back(Summarise(m, r, {phase}));
  }
  out.push_back(Summarise(tf.model, tf.map, present));
  return out;
}

PhaseAgreement ComparePhases(const std::vector<PhaseSetFit>& sets) {
  PhaseAgreement a;
  std::vector<const PhaseSetFit*> single;
  for (const PhaseSetFit& s : sets)
    if (s.phases.size() == 1 && s.converged && std::isfinite(s.cd0_sd) && s.mass_identified) single.push_back(&s);
  if (single.size() < 2) {
    const bool descent_left_out = std::any_of(sets.begin(), sets.end(), [](const PhaseSetFit& s) {
      return s.phases.size() == 1 && s.converged && !s.mass_identified;
    });
    a.note = descent_left_out ? "fewer than two single-phase fits to compare: a descent alone does not identify its "
                                "mass (without a recorded mass), so its polar is not compared"
                              : "fewer than two single-phase fits with a Laplace sd";
    return a;
  }
  std::sort(single.begin(), single.end(), [](const PhaseSetFit* x, const PhaseSetFit* y) { return x->cd0_sd < y->cd0_sd; });
  const PhaseSetFit &p = *single[0], &q = *single[1];
  a.available = true;
  a.first = trajectory::ToString(p.phases.front());
  a.second = trajectory::ToString(q.phases.front());
  a.cd0_z = (p.cd0 - q.cd0) / std::hypot(p.cd0_sd, q.cd0_sd);
  if (std::isfinite(p.e_sd) && std::isfinite(q.e_sd)) a.e_z = (p.e - q.e) / std::hypot(p.e_sd, q.e_sd);
  a.agree = !(std::fabs(a.cd0_z) > 2.0) && !(std::fabs(a.e_z) > 2.0);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s and %s alone: C_D0 %.4f and %.4f (z = %.1f)", a.first.c_str(), a.second.c_str(),
                p.cd0, q.cd0, a.cd0_z);
  a.note = buf;
  a.note += a.agree ? ": they agree" : ": they disagree, so one phase's model does not hold on these flights "
                                       "(a climb not at maximum-climb thrust, a descent not at idle, or the masses)";
  return a;
}

}  // namespace ste::fit
