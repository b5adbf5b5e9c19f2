#include "ste/fit/report.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "internal/text.h"
#include "ste/io/atomic_file.h"
#include "ste/io/trajectory_csv.h"
#include "internal/json_output.h"
#include "ste/units.h"

namespace ste::fit {
namespace {

using nlohmann::json;
using internal::ToValidUtf8;  // every text from input goes through it into JSON

// JSON has no NaN: unknown numbers are null.
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// Whole flights: the idle thrust level, the descents' cuts, each phase alone
// and the agreement of the single-phase polars.
void WholeFlightJson(const TypeFit& fit, const std::vector<std::string>& names, json* out) {
  json& j = *out;
  if (fit.model.has_idle_descent()) {
    const MapResult& m = fit.map;
    const model::IdleThrustLevel& il = fit.model.options.idle_thrust;
    j["map"]["idle_thrust_level"] = Num(m.idle_thrust_level);
    if (m.idle_thrust_level_sampled) {
      j["map"]["idle_thrust_level_sd"] = Num(m.laplace.idle_thrust_level_sd);
      j["map"]["idle_thrust_level_corr_cd0"] = Num(m.laplace.idle_thrust_level_cd0_corr);
    }
    j["idle_thrust"] = {{"prior", {{"mean", il.mean}, {"log_sd", il.log_sd}, {"lower", il.lower},
                                   {"upper", il.upper}, {"sampled", m.idle_thrust_level_sampled}}},
                        {"fraction_of_takeoff", physics::TurbofanThrust::kIdleFraction}};
    j["descent_cuts"] = json::array();
    for (const DescentCut& c : fit.descent_check.cuts)
      j["descent_cuts"].push_back({{"flight", names[c.series]}, {"index", c.series + 1},
                                   {"start_timestamp", io::FormatTimestamp(c.start_s)},
                                   {"end_timestamp", io::FormatTimestamp(c.end_s)}, {"steps", c.steps},
                                   {"mean_excess_cd", Num(c.mean_excess_cd)}});
  }
  if (fit.phase_sets.empty()) return;
  j["phase_sets"] = json::array();
  for (const PhaseSetFit& s : fit.phase_sets) {
    json phases = json::array();
    for (trajectory::FlightPhase p : s.phases) phases.push_back(trajectory::ToString(p));
    j["phase_sets"].push_back({{"phases", phases}, {"series", s.series}, {"steps", s.steps},
                               {"converged", s.converged}, {"cd0", Num(s.cd0)}, {"cd0_sd", Num(s.cd0_sd)},
                               {"e", Num(s.e)}, {"e_sd", Num(s.e_sd)}, {"e_on_prior_bound", s.e_on_prior_bound},
                               {"cd0_contraction", Num(s.cd0_contraction)}, {"e_contraction", Num(s.e_contraction)},
                               {"thrust_factor", Num(s.thrust_factor)}, {"idle_thrust_level", Num(s.idle_thrust_level)},
                               {"thrust_factor_sd", Num(s.thrust_factor_sd)},
                               {"thrust_factor_contraction", Num(s.thrust_factor_contraction)},
                               {"idle_thrust_level_sd", Num(s.idle_thrust_level_sd)},
                               {"idle_thrust_level_contraction", Num(s.idle_thrust_level_contraction)},
                               {"mean_mass_kg", Num(s.mean_mass_kg)}, {"mass_identified", s.mass_identified},
                               {"note", ToValidUtf8(s.note)}});
  }
  const PhaseAgreement a = ComparePhases(fit.phase_sets);
  j["phase_agreement"] = {{"available", a.available}, {"first", a.first}, {"second", a.second},
                          {"cd0_z", Num(a.cd0_z)}, {"e_z", Num(a.e_z)}, {"agree", a.agree},
                          {"note", ToValidUtf8(a.note)}};
}

json FlightJson(const LoadResult& loaded, const TypeFit& fit, int local_index, const std::string& name) {
  const FlightInput& in = loaded.flights[fit.flight_indices[local_index]];
  const trajectory::FlightSeries& s = fit.model.flights[local_index];
  json f;
  f["name"] = name;
  f["index"] = local_index + 1;  // as in the draws' mass_flight.<index>
  f["file"] = ToValidUtf8(in.file);
  f["used"] = true;
  f["rows_read"] = in.rows_read;
  f["steps"] = static_cast<int>(s.size());
  f["dt_s"] = s.dt_s;
  f["dropped"] = json::object();
  f["dropped_by_code"] = json::object();
  for (const auto& [reason, e] : s.dropped) {
    f["dropped"][ToValidUtf8(reason)] = e.count;
    const char* code = trajectory::DropCodeName(e.code);
    f["dropped_by_code"][code] = f["dropped_by_code"].value(code, 0) + e.count;
  }
  f["airspeed_source"] = trajectory::ToString(s.airspeed_source);
  f["phase"] = trajectory::ToString(s.phase);
  f["phases_in_file"] = json::array();
  for (trajectory::FlightPhase p : in.phases_in_file) f["phases_in_file"].push_back(trajectory::ToString(p));
  const model::FlightLayout& lay = fit.model.layout[local_index];
  if (lay.tie_to >= 0)
    f["mass_tie"] = {{"to_index", lay.tie_to + 1},
                     {"burn_kg", lay.tie_burn_kg},
                     {"burn_sd_kg", lay.tie_burn_sd_kg},
                     {"burn_source", lay.tie_burn_recorded ? "recorded fuel flow" : "fuel model"}};
  if (fit.model.options.fuel_burn && fit.model.options.kind == model::ModelKind::kKinematic && !lay.burned_kg.empty())
    f["fuel_burn"] = {{"source", lay.burn_recorded ? "recorded fuel flow" : "fuel model"},
                      {"burn_kg", lay.burned_kg.back()},
                      {"model_burn_kg", lay.model_burn_kg}};
  f["icao24"] = ToValidUtf8(s.icao24);
  f["callsign"] = ToValidUtf8(s.callsign);
  f["start_epoch_s"] = s.t0_epoch_s;
  f["start_timestamp"] = io::FormatTimestamp(s.t0_epoch_s);
  if (s.size()) {
    f["altitude_range_ft"] = {s.altitude_m.front() / units::kFoot_m, s.altitude_m.back() / units::kFoot_m};
  }
  f["mass_kg"] = Num(fit.map.flight_mass_kg[local_index]);
  const auto& sd = fit.map.laplace.flight_mass_sd_kg;
  f["mass_sd_kg"] = Num(local_index < static_cast<int>(sd.size()) ? sd[local_index] : NAN);
  // Mass relative to its prior range: near 0 or 1 means the prior bound holds it.
  const aircraft::MassPrior mp = fit.aircraft.mass_prior();
  f["mass_fraction_of_range"] = Num((fit.map.flight_mass_kg[local_index] - mp.lower_kg) / (mp.upper_kg - mp.lower_kg));
  if (!s.mass_obs_kg.empty()) {
    double sum = 0;
    int n = 0;
    for (double m : s.mass_obs_kg)
      if (std::isfinite(m)) sum += m, ++n;
    if (n) f["recorded_mass_kg"] = sum / n;
  }
  json assumptions = ToValidUtf8(s.assumptions);
  const double m_rec = model::RecordedStartMass(fit.model, local_index);
  const bool mass_observed = fit.model.options.use_recorded_mass && std::isfinite(m_rec) &&
                             fit.model.layout[local_index].mass_block >= 0;
  f["recorded_mass_used"] = mass_observed;
  if (mass_observed)
    assumptions.push_back("recorded mass observes the flight's mass: " + Format("%.0f", m_rec) +
                          " kg at the first step (the recorded values carried back by the fuel burn), sd " +
                          Format("%.1f", 100 * fit.model.options.recorded_mass_rel_sd) + " %");
  else if (std::isfinite(m_rec))
    assumptions.push_back("recorded mass compared with the fit only (not used)");
  f["assumptions"] = assumptions;
  f["warnings"] = ToValidUtf8(s.warnings);
  return f;
}

json SummaryJsonOf(const diagnostics::ParameterSummary& s) {
  return {{"mean", Num(s.mean)}, {"sd", Num(s.sd)},         {"q05", Num(s.q05)},
          {"q50", Num(s.q50)},   {"q95", Num(s.q95)},       {"rhat", Num(s.rhat)},
          {"ess_bulk", Num(s.ess_bulk)}, {"ess_tail", Num(s.ess_tail)}, {"mcse", Num(s.mcse_mean)},
          {"mcse_sd", Num(s.mcse_sd)}};
}

json PosteriorJson(const Posterior& p, const mcmc::SamplerOptions& o) {
  json j;
  j["cd0"] = SummaryJsonOf(p.cd0);
  j["e"] = SummaryJsonOf(p.e);
  j["k"] = SummaryJsonOf(p.k);
  j["flight_mass_kg"] = json::array();
  for (const auto& s : p.flight_mass) j["flight_mass_kg"].push_back(SummaryJsonOf(s));
  if (!p.step_mass.empty()) {
    j["step_mass_kg"] = json::array();
    for (const auto& s : p.step_mass) {
      json e = SummaryJsonOf(s);
      e["name"] = s.name;
      j["step_mass_kg"].push_back(e);
    }
  }
  if (p.has_thrust_factor) {
    j["thrust_factor"] = SummaryJsonOf(p.thrust_factor);
    j["thrust_factor"]["corr_cd0"] = Num(p.thrust_factor_cd0_corr);
    j["thrust_factor"]["corr_mass"] = json::array();
    for (double c : p.thrust_factor_mass_corr) j["thrust_factor"]["corr_mass"].push_back(Num(c));
  }
  if (p.has_idle_thrust_level) {
    j["idle_thrust_level"] = SummaryJsonOf(p.idle_thrust_level);
    j["idle_thrust_level"]["corr_cd0"] = Num(p.idle_thrust_level_cd0_corr);
  }
  j["draws_per_chain"] = p.draws_per_chain;
  j["draws_completed_per_chain"] = p.draws_completed;
  j["interrupted"] = p.interrupted;
  j["settings"] = {{"algorithm", mcmc::ToString(o.algorithm)}, {"chains", o.chains}, {"warmup", o.warmup},
                   {"draws", o.draws}, {"target_accept", o.target_accept}, {"max_depth", o.max_depth},
                   {"metric", mcmc::ToString(o.metric)}, {"integrator", mcmc::ToString(o.integrator)},
                   {"metric_adapted", p.raw.options.adapt_metric},
                   {"whitened", p.reparameterised}, {"sheared_along_e", p.sheared_along_e},
                   {"cd0_transform", p.cd0_transform == model::Cd0Transform::kSoftplus ? "softplus" : "exp"},
                   {"whitening_centre", ToString(p.whitening_centre)},
                   {"whitening_centre_e", Num(p.whitening_centre_e)},
                   {"seed", o.seed}, {"init_jitter", o.init_jitter}};
  return j;
}

json DiagnosticsJson(const Posterior& p) {
  json j;
  j["chains"] = json::array();
  int div = 0, depth = 0;
  for (const auto& c : p.chains) {
    div += c.divergences;
    depth += c.max_depth_hits;
    j["chains"].push_back({{"divergences", c.divergences}, {"divergences_warmup", c.divergences_warmup},
                           {"max_depth_hits", c.max_depth_hits}, {"ebfmi", Num(c.ebfmi)},
                           {"step_size", Num(c.step_size)}, {"mean_leapfrogs", Num(c.mean_leapfrogs)},
                           {"mean_accept_stat", Num(c.mean_accept)}, {"warmup_s", c.warmup_seconds},
                           {"sampling_s", c.sampling_seconds}, {"gradient_evaluations", c.evaluations},
                           {"interrupted", c.interrupted}, {"error", c.error}});
  }
  j["divergences"] = div;
  j["max_depth_hits"] = depth;
  j["warnings"] = ToValidUtf8(Messages(p.warnings));
  return j;
}

}  // namespace

std::string SummaryJson(const FitRequest& req, const LoadResult& loaded, const TypeFit& fit, const RunInfo& run,
                        const Posterior* posterior) {
  json j;
  j["tool"] = run.tool;
  j["version"] = run.version;
  j["command"] = ToValidUtf8(run.command_line);
  j["type"] = ToValidUtf8(fit.typecode);
  j["interrupted"] = run.interrupted;
  const auto& ac = fit.aircraft;
  const aircraft::MassPrior mp = ac.mass_prior();
  j["aircraft"] = {{"name", ac.name},
                   {"wing_area_m2", ac.wing_area_m2},
                   {"aspect_ratio", ac.aspect_ratio},
                   {"engine", ac.engine.name},
                   {"engine_choice", req.engine_name.empty() ? ToString(req.engine_choice) : "named"},
                   {"n_engines", ac.n_engines},
                   {"mass_prior_kg", {{"mean", mp.mean_kg}, {"sd", mp.sd_kg}, {"lower", mp.lower_kg}, {"upper", mp.upper_kg}}}};
  const auto& mo = fit.model.options;
  j["model"] = model::ToString(mo.kind);
  j["mass_model"] = model::ToString(mo.mass_model);
  j["model_options"] = {{"cd0_prior", {{"mean", mo.cd0_prior_mean}, {"sd", mo.cd0_prior_sd}}},
                        {"e_prior", mo.e_prior_flat()
                                        ? nlohmann::json{{"dist", "uniform"}, {"min", mo.e_min}, {"max", mo.e_max}}
                                        : nlohmann::json{{"dist", "truncated_normal"}, {"mean", mo.e_prior_mean},
                                                         {"sd", mo.e_prior_sd}, {"min", mo.e_min}, {"max", mo.e_max}}},
                        {"sigma_cd", fit.map.sigma_cd},
                        {"sigma_cd_estimated", mo.estimate_sigma_cd},
                        {"thrust_form", physics::ToString(mo.thrust_form)},
                        {"dT_K", mo.dT_K},
                        {"fuel_burn", mo.fuel_burn}};
  if (mo.kind == model::ModelKind::kKinematic)
    j["model_options"]["state_prior_normaliser"] =
        mo.state_prior_normaliser && mo.mass_model == model::MassModel::kPerFlight;
  if (mo.kind == model::ModelKind::kPaper)
    j["model_options"]["observation_sigmas"] = {{"v_mps", mo.sigma_v_mps}, {"a_mps2", mo.sigma_a_mps2},
                                                {"vs_mps", mo.sigma_vs_mps}, {"tau_K", mo.sigma_tau_K},
                                                {"h_m", mo.sigma_h_m}, {"gamma_deg", mo.sigma_gamma_deg}};
  else
    j["model_options"]["observation_sigmas"] = {{"h_m", mo.obs_sigma_h_m}, {"v_mps", mo.obs_sigma_v_mps},
                                                {"vs_mps", mo.obs_sigma_vs_mps},
                                                {"accel_walk_mps2", mo.accel_walk_sd_mps2},
                                                {"vaccel_walk_mps2", mo.vaccel_walk_sd_mps2}};
  j["flights"] = json::array();
  const std::vector<std::string> names = FlightNames(fit);
  for (int i = 0; i < static_cast<int>(fit.flight_indices.size()); ++i)
    j["flights"].push_back(FlightJson(loaded, fit, i, names[i]));
  j["skipped"] = json::array();
  for (const auto& f : loaded.flights)
    if (!f.usable && (f.typecode.empty() || f.typecode == fit.typecode))
      j["skipped"].push_back(
          {{"file", ToValidUtf8(f.file)}, {"reason", ToValidUtf8(f.error)}, {"error_kind", io::ErrorKindName(f.error_kind)}});
  j["steps_used"] = fit.model.num_steps();
  j["drag_terms"] = fit.model.num_drag_terms();
  j["parameters"] = fit.model.program.num_parameters();
  j["assumptions"] = ToValidUtf8(fit.assumptions);
  const MapResult& m = fit.map;
  j["map"] = {{"cd0", Num(m.cd0)},
              {"e", Num(m.e)},
              {"k", Num(m.k)},
              {"cd0_sd", Num(m.laplace.cd0_sd)},
              {"e_sd", Num(m.laplace.e_sd)},
              {"e_on_prior_bound", m.e_on_prior_bound},
              {"k_sd", Num(m.laplace.k_sd)},
              {"cd0_e_corr", Num(m.laplace.cd0_e_corr)},
              {"laplace_ok", m.laplace.ok},
              {"cost", Num(m.cost)},
              {"initial_cost", Num(m.initial_cost)},
              {"rms_delta_cd", Num(m.rms_delta_cd)},
              {"converged", m.converged},
              {"termination", m.termination},
              {"iterations", m.iterations},
              {"global_start", {{"used", m.global_start_used}, {"improved", m.global_start_improved},
                                {"note", m.global_start_note}}},
              {"sigma_profile_steps", m.sigma_profile_steps},
              {"solver_report", m.solver_report}};
  j["map"]["thrust_factor"] = Num(m.thrust_factor);
  if (m.thrust_factor_sampled) {
    j["map"]["thrust_factor_sd"] = Num(m.laplace.thrust_factor_sd);
    j["map"]["thrust_factor_corr_cd0"] = Num(m.laplace.thrust_factor_cd0_corr);
    j["map"]["thrust_factor_corr_mass"] = json::array();
    for (double c : m.laplace.thrust_factor_mass_corr) j["map"]["thrust_factor_corr_mass"].push_back(Num(c));
  }
  WholeFlightJson(fit, names, &j);
  const ThrustLevelChoice& tc = fit.thrust;
  j["thrust_calibration"] = {{"source", ToString(tc.source)},
                             {"factor_prior", {{"mean", tc.level.mean}, {"log_sd", tc.level.log_sd},
                                               {"sampled", fit.model.thrust_level_block >= 0}}},
                             {"note", ToValidUtf8(tc.note)}};
  if (tc.source == FitRequest::ThrustSource::kCalibration) {
    const aircraft::ThrustCalibration& r = tc.record;
    j["thrust_calibration"]["table"] = ToValidUtf8(tc.table);
    j["thrust_calibration"]["engine_matched"] = tc.engine_matched;
    j["thrust_calibration"]["record"] = {{"engine", ToValidUtf8(r.engine)}, {"factor", r.factor},
                                         {"log_sd", r.log_sd}, {"flights", r.flights},
                                         {"types", ToValidUtf8(r.types)},
                                         {"altitude_band_ft", ToValidUtf8(r.altitude_band_ft)},
                                         {"speed_band_kt", ToValidUtf8(r.speed_band_kt)},
                                         {"data_date", ToValidUtf8(r.data_date)}, {"method", ToValidUtf8(r.method)},
                                         {"source", ToValidUtf8(r.source)}, {"line", r.line}};
  }
  const Identifiability id = AssessIdentifiability(fit, posterior);
  j["identifiability"] = {{"cd0_contraction", Num(id.cd0_contraction)},
                          {"e_contraction", Num(id.e_contraction)},
                          {"source", id.source},
                          {"verdict", id.verdict}};
  // The run's findings, coded, and their messages alone in `warnings`.
  std::vector<Finding> findings = MapWarnings(fit, posterior);
  if (posterior) findings.insert(findings.end(), posterior->warnings.begin(), posterior->warnings.end());
  j["warnings"] = ToValidUtf8(Messages(findings));
  j["findings"] = json::array();
  for (const Finding& f : findings) {
    json values = json::object();
    for (const auto& [name, v] : f.values) values[name] = std::isfinite(v) ? json(v) : json(nullptr);
    j["findings"].push_back({{"code", ToString(f.code)}, {"severity", ToString(f.severity())},
                             {"subject", ToValidUtf8(f.subject)}, {"values", values},
                             {"message", ToValidUtf8(f.message)}});
  }
  j["map"]["notes"] = MapNotes(fit, posterior);
  if (posterior) {
    j["posterior"] = PosteriorJson(*posterior, req.sampler);
    j["diagnostics"] = DiagnosticsJson(*posterior);
    for (size_t i = 0; i < posterior->flight_mass.size() && i < j["flights"].size(); ++i)
      j["flights"][i]["mass_posterior_kg"] = SummaryJsonOf(posterior->flight_mass[i]);
  }
  j["notes"] = ToValidUtf8(loaded.notes);
  j["timing"] = {{"read_s", loaded.read_seconds},
                 {"preprocess_s", loaded.preprocess_seconds},
                 {"map_s", m.map_seconds},
                 {"global_start_s", m.global_seconds},
                 {"covariance_s", m.covariance_seconds},
                 {"sampling_s", posterior ? posterior->seconds : 0.0},
                 {"total_s", run.total_seconds}};
  return internal::VersionedJson(j, 2);
}

void WriteStepsCsv(const TypeFit& fit, const std::string& path) {
  io::AtomicFile out(path);
  std::ostream& s = out.stream();
  s << "flight,file,time_s,timestamp,h_obs_m,h_m,tas_obs_mps,tas_mps,accel_obs_mps2,accel_mps2,vs_obs_mps,vs_mps,"
       "gamma_obs_rad,gamma_rad,tau_K,mass_kg,thrust_N,cl,cd,cd_polar,delta_cd,in_fit\n";
  auto quoted = [](const std::string& text) {
    if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
    std::string q = "\"";
    for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  const std::vector<std::string> names = FlightNames(fit);
  char buf[512];
  for (int f = 0; f < static_cast<int>(fit.model.flights.size()); ++f) {
    const auto steps = fit.model.Steps(fit.map.x.data(), f);
    const trajectory::FlightSeries& flight = fit.model.flights[f];
    const std::string prefix = quoted(names[f]) + ',' + quoted(flight.file) + ',';
    for (const auto& r : steps) {
      std::snprintf(buf, sizeof buf,
                    "%.3f,%.3f,%.4f,%.4f,%.5f,%.5f,%.4f,%.4f,%.6f,%.6f,%.4f,%.2f,%.1f,%.6f,%.6f,%.6f,%.6f,%d",
                    r.h_obs_m, r.h_m, r.tas_obs_mps, r.tas_mps, r.accel_obs_mps2, r.accel_mps2, r.vs_obs_mps,
                    r.vs_mps, r.gamma_obs_rad, r.gamma_rad, r.tau_K, r.mass_kg, r.thrust_N, r.cl, r.cd_energy,
                    r.cd_polar, r.delta_cd, r.has_drag_term ? 1 : 0);
      char time_buf[32];
      std::snprintf(time_buf, sizeof time_buf, "%.3f", r.time_s);
      s << prefix << time_buf << ',' << io::FormatTimestamp(flight.t0_epoch_s + r.time_s) << ',' << buf << '\n';
    }
  }
  out.Commit();
}

namespace {

// A climb-only fit of files that also hold phases it could fit: say which,
// and how to ask for them (the default stays the paper's window).
std::string UnusedPhasesHint(const LoadResult& loaded, const TypeFit& fit) {
  std::vector<trajectory::FlightPhase> fitted, unused;
  for (const trajectory::FlightSeries& s : fit.model.flights)
    if (std::find(fitted.begin(), fitted.end(), s.phase) == fitted.end()) fitted.push_back(s.phase);
  int files = 0;
  std::set<std::string> seen;  // a whole flight's series share their file
  for (int i : fit.flight_indices) {
    const FlightInput& in = loaded.flights[i];
    if (!seen.insert(in.file).second) continue;
    bool more = false;
    for (trajectory::FlightPhase p : in.phases_in_file)
      if (std::find(fitted.begin(), fitted.end(), p) == fitted.end()) {
        more = true;
        if (std::find(unused.begin(), unused.end(), p) == unused.end()) unused.push_back(p);
      }
    files += more;
  }
  if (files == 0) return {};
  std::string names;
  for (trajectory::FlightPhase p : unused) names += (names.empty() ? "" : ", ") + std::string(trajectory::ToString(p));
  const bool descent = std::any_of(unused.begin(), unused.end(), [](trajectory::FlightPhase p) {
    return p == trajectory::FlightPhase::kDescent || p == trajectory::FlightPhase::kDescentLow;
  });
  return std::to_string(files) + " of " + std::to_string(seen.size()) + (seen.size() == 1 ? " file" : " files") +
         (files == 1 ? " also holds " : " also hold ") + names + ", not fitted" +
         (descent ? ": --phases climb,descent adds the idle descent, which ties the masses (docs/model.md#whole-flights)"
                  : " (--phases; docs/model.md#whole-flights)");
}

}  // namespace

std::string HumanSummary(const LoadResult& loaded, const TypeFit& fit, const Posterior* post) {
  std::ostringstream o;
  const MapResult& m = fit.map;
  o << fit.typecode << " (" << fit.aircraft.name << "), model " << model::ToString(fit.model.options.kind) << ", "
    << fit.flight_indices.size() << (fit.flight_indices.size() == 1 ? " flight, " : " flights, ")
    << fit.model.num_steps() << " steps\n";
  auto pm = [](double v, double sd, const char* fmt) {
    std::string s = Format(fmt, v);
    if (std::isfinite(sd)) s += " +- " + Format(fmt, sd);
    return s;
  };
  o << "  C_D0 = " << pm(m.cd0, m.laplace.cd0_sd, "%.4f") << "\n";
  if (m.e_on_prior_bound) {
    // At a bound the mode is not a stationary point: a Laplace sd of e or k
    // would be read as the data's and can exceed the prior's whole width.
    o << "  k    = " << Format("%.4f", m.k) << "   (MAP; e on a prior bound: no Laplace sd)\n";
    o << "  e    = " << Format("%.3f", m.e) << "   (MAP, on a bound of its prior: no Laplace sd)\n";
  } else {
    o << "  k    = " << pm(m.k, m.laplace.k_sd, "%.4f") << "\n";
    o << "  e    = " << pm(m.e, m.laplace.e_sd, "%.3f") << "   (MAP +- Laplace sd)\n";
  }
  if (m.thrust_factor_sampled)
    o << "  thrust factor f = " << pm(m.thrust_factor, m.laplace.thrust_factor_sd, "%.3f") << "   (T = f T_max; prior "
      << ToString(fit.thrust.source) << ")\n";
  else
    o << "  thrust factor f = " << Format("%.3f", m.thrust_factor) << "   (held; " << ToString(fit.thrust.source) << ")\n";
  if (fit.model.has_idle_descent())
    o << "  idle thrust level = " << pm(m.idle_thrust_level, m.laplace.idle_thrust_level_sd, "%.3f")
      << "   (T = level x " << Format("%.2f", physics::TurbofanThrust::kIdleFraction) << " T_takeoff in descents"
      << (m.idle_thrust_level_sampled ? "" : "; held") << ")\n";
  const std::vector<std::string> names = FlightNames(fit);
  for (size_t i = 0; i < fit.flight_indices.size(); ++i) {
    const auto& sd = m.laplace.flight_mass_sd_kg;
    o << "  mass " << names[i] << " = " << pm(m.flight_mass_kg[i], i < sd.size() ? sd[i] : NAN, "%.0f") << " kg\n";
  }
  if (post && post->draws_per_chain >= 4) {
    // The unit stands after the numbers it belongs to (mean +- sd, the interval), not after the ESS.
    auto q = [](const diagnostics::ParameterSummary& s, const char* fmt, const std::string& unit = "") {
      return Format(fmt, s.mean) + " +- " + Format(fmt, s.sd) + unit + "  [" + Format(fmt, s.q05) + ", " +
             Format(fmt, s.q95) + "]" + unit + "  R-hat " + Format("%.3f", s.rhat) + ", ESS " +
             Format("%.0f", s.ess_bulk);
    };
    o << "  posterior (" << post->chains.size() << " chains x " << post->draws_per_chain << " draws, mean +- sd [5%, 95%]):\n";
    o << "    C_D0 = " << q(post->cd0, "%.4f") << "\n";
    o << "    k    = " << q(post->k, "%.4f") << "\n";
    o << "    e    = " << q(post->e, "%.3f") << "\n";
    if (post->has_thrust_factor) o << "    f    = " << q(post->thrust_factor, "%.3f") << "\n";
    if (post->has_idle_thrust_level) o << "    idle = " << q(post->idle_thrust_level, "%.3f") << "\n";
    for (size_t i = 0; i < post->flight_mass.size(); ++i)
      o << "    mass " << (i < names.size() ? names[i] : std::to_string(i + 1)) << " = "
        << q(post->flight_mass[i], "%.0f", " kg") << "\n";
    int div = 0;
    for (const auto& c : post->chains) div += c.divergences;
    o << "    " << div << " divergences, sampling " << Format("%.2f", post->seconds) << " s\n";
    for (const auto& w : post->warnings) o << "  warning: " << w.message << "\n";
  }
  if (!fit.phase_sets.empty()) {
    o << "  by phase (MAP +- Laplace sd; contraction of the prior of e, and of a sampled level's):\n";
    for (const PhaseSetFit& s : fit.phase_sets) {
      std::string name;
      for (trajectory::FlightPhase p : s.phases) name += (name.empty() ? "" : "+") + std::string(trajectory::ToString(p));
      name.resize(std::max<size_t>(name.size(), 22), ' ');
      o << "    " << name << " C_D0 " << pm(s.cd0, s.cd0_sd, "%.4f") << "  e "
        << pm(s.e, s.e_sd, "%.3f") << (s.e_on_prior_bound ? " (bound)" : "") << "  contraction "
        << Format("%.2f", s.e_contraction);
      if (std::isfinite(s.thrust_factor_contraction))
        o << "  f " << pm(s.thrust_factor, s.thrust_factor_sd, "%.3f") << " (contraction "
          << Format("%.2f", s.thrust_factor_contraction) << ")";
      if (std::isfinite(s.idle_thrust_level_contraction))
        o << "  f_idle " << pm(s.idle_thrust_level, s.idle_thrust_level_sd, "%.2f") << " (contraction "
          << Format("%.2f", s.idle_thrust_level_contraction) << ")";
      o << "  (" << s.series << " series, " << s.steps << " steps)"
        << (s.mass_identified ? "" : "  mass not identified") << "\n";
    }
    o << "  " << ComparePhases(fit.phase_sets).note << "\n";
  }
  if (std::string hint = UnusedPhasesHint(loaded, fit); !hint.empty()) o << "  " << hint << "\n";
  o << "  " << AssessIdentifiability(fit, post).verdict << "\n";
  for (const auto& w : MapWarnings(fit, post)) o << "  warning: " << w.message << "\n";
  for (const auto& n : MapNotes(fit, post)) o << "  note: " << n << "\n";
  o << "  MAP in " << Format("%.3f", m.map_seconds) << " s (" << m.termination << ", " << m.iterations
    << " iterations)\n";
  return o.str();
}

}  // namespace ste::fit
