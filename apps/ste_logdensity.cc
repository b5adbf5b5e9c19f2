// ste_logdensity: the engine's STE model of one aircraft type, exported so that
// a re-implementation (PyMC, NumPyro, Stan: bench/peers/) can be checked against
// it. Reads and preprocesses the flights as ste_fit does, builds the same model,
// and writes into --export DIR:
//   model.json         aircraft and thrust constants, priors, sigmas, parameter layout
//   observations.csv   per flight and step the preprocessed values the model is centred on
//   points.json        two points in constrained space (A: MAP or observed, B: A perturbed)
//   logdensity.json    log density (constrained, no Jacobian, unnormalised) and its gradient
// The log density is the model program's: the cost functions Ceres minimises and
// the sampler evaluates (model::ModelProgram), checked against model::SteLogDensity.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "version_and_parse.h"
#include "aircraft_table_options.h"
#include "clean_config_option.h"
#include "e_prior_option.h"
#include "ste/services/exit_codes.h"
#include "ste/build_info.h"
#include "ste/fit/pipeline.h"
#include "ste/fit/request_check.h"
#include "internal/json_output.h"
#include "internal/text.h"
#include "ste/io/atomic_file.h"
#include "ste/io/errors.h"
#include "ste/mcmc/transforms.h"
#include "ste/model/log_density.h"
#include "ste/physics/constants.h"
#include "ste/units.h"

namespace {

using namespace ste;
using nlohmann::json;

int Fail(int code, const std::string& msg) {
  std::cerr << "ste_logdensity: " << msg << "\n";
  return code;
}

// Names of every element of the flat parameter vector. Paper-model states are
// {V, a, VS, tau, h, gamma}, kinematic states {h, V}: "state.<flight>.<step>.<element>",
// flights and steps counted from 1 (the block names; observations.csv counts the same).
std::vector<std::string> LayoutNames(const model::SteModel& m) {
  static const char* kPaper[6] = {"V", "a", "VS", "tau", "h", "gamma"};
  static const char* kKinematic[2] = {"h", "V"};
  std::vector<std::string> names(m.program.num_parameters());
  for (const model::ParameterBlock& b : m.program.blocks()) {
    if (b.name == "polar") {
      names[b.offset] = "cd0";
      names[b.offset + 1] = "e";
      continue;
    }
    const bool state = b.name.rfind("state.", 0) == 0;
    for (int i = 0; i < b.size; ++i) {
      std::string n = b.name;
      if (state && m.options.kind == model::ModelKind::kPaper && b.size == 6) n += std::string(".") + kPaper[i];
      else if (state && b.size == 2) n += std::string(".") + kKinematic[i];
      else if (b.size > 1) n += "." + std::to_string(i + 1);
      names[b.offset + i] = n;
    }
  }
  return names;
}

// Log density in constrained space without Jacobian, and its gradient, from the
// model program's posterior terms (-cost, -d cost / dx; not the MAP-only term).
bool ProgramLogDensity(const model::SteModel& m, const std::vector<double>& x, double* lp, std::vector<double>* g) {
  double cost = 0;
  g->assign(x.size(), 0.0);
  if (!m.program.AccumulateTerms(x.data(), model::PosteriorTerms(m.program), &cost, g->data()) ||
      !std::isfinite(cost))
    return false;
  *lp = -cost;
  for (double& v : *g) v = -v;
  return true;
}

// The same through the sampler's target (unconstrained, with Jacobian), mapped
// back: lp_x = lp_u - log J, d lp_x / dx = (d lp_u / du - d log J / du) / (dx / du).
// Returns the largest relative difference of the gradient to the program's
// (the log densities differ by a constant only, compared in the caller).
bool SamplerLogDensity(const model::SteModel& m, const std::vector<double>& x, double* lp, std::vector<double>* g) {
  const model::SteLogDensity target(m);  // unsheared: its coordinates are the transforms' own
  std::vector<mcmc::Bijection> tf;
  for (int i = 0; i < target.Dimension(); ++i) tf.push_back(target.transform(i));
  Eigen::VectorXd u(x.size());
  for (size_t i = 0; i < x.size(); ++i) u[i] = tf[i].Inverse(x[i]);
  Eigen::VectorXd gu;
  const double lpu = target.Evaluate(u, &gu);
  if (!std::isfinite(lpu)) return false;
  double log_jac = 0;
  g->resize(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    log_jac += tf[i].LogJacobian(u[i]);
    (*g)[i] = (gu[i] - tf[i].DLogJacobianDu(u[i])) / tf[i].DxDu(u[i]);
  }
  *lp = lpu - log_jac;
  return true;
}

// Scale of a parameter for the deterministic perturbation of point B.
double PerturbScale(const model::SteModel& m, const std::string& name) {
  const model::ModelOptions& o = m.options;
  const aircraft::MassPrior mp = m.aircraft.mass_prior();
  if (name == "cd0") return 0.002;
  if (name == "e") return 0.2 * (o.e_max - o.e_min);
  if (name.rfind("mass", 0) == 0) return 0.02 * mp.sd_kg;
  auto ends = [&](const char* s) {
    const std::string suf = std::string(".") + s;
    return name.size() > suf.size() && name.compare(name.size() - suf.size(), suf.size(), suf) == 0;
  };
  if (o.kind == model::ModelKind::kPaper) {
    if (ends("V")) return 0.2 * o.sigma_v_mps;
    if (ends("a")) return 0.2 * o.sigma_a_mps2;
    if (ends("VS")) return 0.2 * o.sigma_vs_mps;
    if (ends("tau")) return 0.2 * o.sigma_tau_K;
    if (ends("h")) return 0.2 * o.sigma_h_m;
    if (ends("gamma")) return 0.2 * o.sigma_gamma_deg * units::kDeg_rad;
  } else {
    if (ends("h")) return 0.2 * o.obs_sigma_h_m;
    if (ends("V")) return 0.2 * o.obs_sigma_v_mps;
  }
  return 0.0;
}

// x moved strictly inside its bounds by `inside` times the bounded width.
std::vector<double> Inside(const model::SteModel& m, std::vector<double> x, double inside) {
  for (const model::ParameterBlock& b : m.program.blocks())
    for (int i = 0; i < b.size; ++i) {
      double& v = x[b.offset + i];
      const double lo = b.lower[i], hi = b.upper[i];
      const double w = (std::isfinite(lo) && std::isfinite(hi)) ? inside * (hi - lo) : 1e-9;
      if (std::isfinite(lo)) v = std::max(v, lo + w);
      if (std::isfinite(hi)) v = std::min(v, hi - w);
    }
  return x;
}

json ModelJson(const fit::FitRequest& req, const model::SteModel& m, const std::vector<std::string>& names) {
  const auto& ac = m.aircraft;
  const auto& th = m.context.thrust;
  const auto refs = th.References<physics::IsaAtmosphere>(0.0);
  const aircraft::MassPrior mp = ac.mass_prior();
  const model::ModelOptions& o = m.options;
  json j;
  j["type"] = ac.typecode;
  j["model"] = model::ToString(o.kind);
  j["mass_model"] = model::ToString(o.mass_model);
  j["fuel_burn"] = o.fuel_burn && o.kind == model::ModelKind::kKinematic;
  j["thrust_form"] = physics::ToString(o.thrust_form);
  j["sigma_cd"] = o.sigma_cd;
  j["dT_K"] = o.dT_K;
  j["aircraft"] = {{"wing_area_m2", ac.wing_area_m2},
                   {"aspect_ratio", ac.aspect_ratio},
                   {"n_engines", ac.n_engines},
                   {"cruise_height_m", ac.cruise_height_m},
                   {"cruise_mach_aircraft", ac.cruise_mach},
                   {"oew_kg", ac.oew_kg},
                   {"mtow_kg", ac.mtow_kg}};
  j["engine"] = {{"name", ac.engine.name},
                 {"choice", req.engine_name.empty() ? aircraft::ToString(req.engine_choice) : "named"},
                 {"max_thrust_N", ac.engine.max_thrust_N},
                 {"bpr", ac.engine.bpr},
                 {"fuel_flow_climb_kg_s", ac.engine.fuel_flow_climb_kg_s}};
  // What the climb-thrust function uses (docs/model.md, include/ste/physics/thrust.h).
  j["thrust"] = {{"n_engines", th.n_engines()},
                 {"cruise_thrust_per_engine_N", th.cruise_thrust_per_engine_N()},
                 {"reference_thrust_N", th.reference_thrust_N()},
                 {"cruise_mach", th.cruise_mach()},
                 {"cruise_height_m", ac.cruise_height_m},
                 {"p_cr_Pa", refs.p_cr_Pa},
                 {"p10_Pa", refs.p10_Pa},
                 {"v_ref_cas_mps", refs.v_ref_mps},
                 {"smooth_speed_floor_kt", 10.0},
                 {"smooth_speed_width_kt", 0.1},
                 {"smooth_roc_eps_fpm2", 1e-6},
                 {"blend_width_ft", 200.0},
                 {"blend_skip_below_ft", 3600.0}};
  j["constants"] = {{"g0_mps2", physics::kG0_mps2},
                    {"R_J_per_kgK", physics::kGasConstantAir},
                    {"gamma_air", physics::kHeatCapacityRatio},
                    {"T0_K", physics::kSeaLevelTemp_K},
                    {"p0_Pa", physics::kSeaLevelPressure_Pa},
                    {"rho0_kgpm3", physics::kSeaLevelDensity_kgpm3},
                    {"lapse_K_per_m", physics::kLapseRate_K_per_m},
                    {"tropopause_m", physics::kTropopause_m},
                    {"tropopause_T_K", physics::kTropopauseTemp_K},
                    {"knot_mps", units::kKnot_mps},
                    {"foot_m", units::kFoot_m},
                    {"fpm_mps", units::kFootPerMinute_mps}};
  j["priors"] = {{"cd0", {{"dist", "normal"}, {"mean", o.cd0_prior_mean}, {"sd", o.cd0_prior_sd}, {"lower", 0.0}}},
                 {"e", o.e_prior_flat() ? json{{"dist", "uniform"}, {"lower", o.e_min}, {"upper", o.e_max}}
                                        : json{{"dist", "truncated_normal"}, {"mean", o.e_prior_mean},
                                               {"sd", o.e_prior_sd}, {"lower", o.e_min}, {"upper", o.e_max}}},
                 {"mass", {{"dist", "truncated_normal"}, {"mean", mp.mean_kg}, {"sd", mp.sd_kg},
                           {"lower", mp.lower_kg}, {"upper", mp.upper_kg}}}};
  if (o.kind == model::ModelKind::kPaper)
    j["observation_sigmas"] = {{"V", o.sigma_v_mps}, {"a", o.sigma_a_mps2}, {"VS", o.sigma_vs_mps},
                               {"tau", o.sigma_tau_K}, {"h", o.sigma_h_m},
                               {"gamma", o.sigma_gamma_deg * units::kDeg_rad}};
  else
    j["observation_sigmas"] = {{"h", o.obs_sigma_h_m}, {"V", o.obs_sigma_v_mps}, {"VS", o.obs_sigma_vs_mps},
                               {"accel_walk_sd", o.accel_walk_sd_mps2}, {"vaccel_walk_sd", o.vaccel_walk_sd_mps2}};
  json flights = json::array();
  for (size_t f = 0; f < m.flights.size(); ++f)
    flights.push_back({{"index", f}, {"file", internal::ToValidUtf8(m.flights[f].file)}, {"steps", m.flights[f].size()},
                       {"dt_s", m.flights[f].dt_s}, {"airspeed_source", trajectory::ToString(m.flights[f].airspeed_source)}});
  j["flights"] = flights;
  json bounds = json::array();
  for (const model::ParameterBlock& b : m.program.blocks())
    for (int i = 0; i < b.size; ++i) {
      auto bound = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
      bounds.push_back({bound(b.lower[i]), bound(b.upper[i])});
    }
  j["layout"] = names;
  j["bounds"] = bounds;
  j["n_parameters"] = names.size();
  j["log_density"] = "constrained space, no Jacobian, unnormalised (additive constants dropped)";
  return j;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string ObservationsCsv(const model::SteModel& m) {
  std::ostringstream s;
  s << "flight,step,t_s,V_mps,a_mps2,VS_mps,tau_K,h_m,gamma_rad,h_obs_m,V_obs_mps,VS_obs_mps,burned_kg,"
       "wind_accel_mps2,load_factor\n";
  for (size_t f = 0; f < m.flights.size(); ++f) {
    const auto& fl = m.flights[f];
    const auto& lay = m.layout[f];
    for (size_t t = 0; t < fl.size(); ++t) {
      s << f + 1 << ',' << t + 1 << ',' << Num(fl.time_s[t]) << ',' << Num(fl.tas_mps[t]) << ',' << Num(fl.accel_mps2[t])
        << ',' << Num(fl.vs_mps[t]) << ',' << Num(lay.tau_K[t]) << ',' << Num(fl.altitude_m[t]) << ','
        << Num(fl.gamma_rad[t]) << ',' << Num(trajectory::ObservedOr(fl.altitude_obs_m, t, fl.altitude_m[t])) << ','
        << Num(trajectory::ObservedOr(fl.tas_obs_mps, t, fl.tas_mps[t])) << ','
        << Num(trajectory::ObservedOr(fl.vs_obs_mps, t, fl.vs_mps[t])) << ',' << Num(lay.burned_kg[t]) << ','
        << Num(model::WindAcceleration(fl, t)) << ',' << Num(model::RollLoadFactor(fl, t)) << '\n';
    }
  }
  return s.str();
}

// logdensity.json: the log density and its gradient at each point. For the
// points A and B (compare_sampler) also the sampler's target at each, whose
// gradient mapped back must equal the model's, and logp(A) - logp(B).
json LogDensityJson(const model::SteModel& m, const std::vector<std::string>& names,
                    const std::vector<std::pair<std::string, std::vector<double>>>& pts, bool compare_sampler) {
  json ld;
  ld["log_density"] = "constrained space, no Jacobian, unnormalised";
  ld["layout"] = names;
  double max_sampler_rel = 0;
  for (const auto& [name, x] : pts) {
    double lp = 0;
    std::vector<double> g;
    json e;
    if (!ProgramLogDensity(m, x, &lp, &g)) {
      e["logp"] = nullptr;
      e["error"] = "the model cannot be evaluated at this point";
    } else {
      e["logp"] = lp;
      e["grad"] = g;
      if (compare_sampler) {  // the sampler's target, mapped back, must give the same gradient
        double lps = 0;
        std::vector<double> gs;
        if (SamplerLogDensity(m, x, &lps, &gs))
          for (size_t i = 0; i < g.size(); ++i)
            max_sampler_rel = std::max(max_sampler_rel, std::fabs(gs[i] - g[i]) / std::max(1.0, std::fabs(g[i])));
        e["logp_sampler_target"] = lps;
      }
    }
    ld["points"][name] = e;
  }
  if (compare_sampler) {
    const json& a = ld["points"]["A"]["logp"];
    const json& b = ld["points"]["B"]["logp"];
    ld["logp_A_minus_B"] = a.is_number() && b.is_number() ? json(a.get<double>() - b.get<double>()) : json(nullptr);
    ld["sampler_target_gradient_max_rel_diff"] = max_sampler_rel;
  }
  return ld;
}

}  // namespace

int main(int argc, char** argv) {
  fit::FitRequest req;  // defaults are the library's (the option structs'), as in ste_fit
  std::vector<std::string> inputs;
  std::string model_name = model::ToString(req.model.kind), engine = aircraft::ToString(req.engine_choice),
              thrust = physics::ToString(req.model.thrust_form), export_dir, point = "map", points_file;
  std::string aircraft_file, engines_file;
  double sigma_cd = req.model.sigma_cd;
  bool no_fuel_burn = false, quiet = false;
  CLI::App app{"ste_logdensity " STE_VERSION
               ": export the STE model of one aircraft type (constants, priors, layout, preprocessed\n"
               "observations) and its log density and gradient at two points, for checking re-implementations."};
  app.add_option("inputs", inputs, "Trajectory CSV files or directories (one aircraft type)")->required();
  app.add_option("--type", req.type_override, "ICAO type designator for files without a typecode column");
  app.add_option("--model", model_name, "Model: kinematic or paper")
      ->check(CLI::IsMember({"kinematic", "paper"}))
      ->capture_default_str();
  app.add_option("--engine", engine, "Engine: default, max-thrust or an engine name from data/engines.csv")
      ->capture_default_str();
  cli::AddAircraftTableOptions(app, &aircraft_file, &engines_file);
  app.add_option("--thrust-form", thrust, "Thrust model form: smooth or exact")
      ->check(CLI::IsMember({"smooth", "exact"}))
      ->capture_default_str();
  cli::EPriorCli e_prior_cli;
  cli::AddEPriorOptions(app, &req.model, &e_prior_cli);
  app.add_option("--sigma-cd", sigma_cd, "Noise of Delta C_D (dimensionless)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--no-fuel-burn", no_fuel_burn, "Kinematic model: constant mass within a flight");
  app.add_option("--climb-floor", req.preprocess.climb_floor_ft, "Lower end of the climb window [ft]")
      ->capture_default_str();
  app.add_option("--climb-ceiling", req.preprocess.climb_ceiling_ft, "Upper end of the climb window [ft]")
      ->capture_default_str();
  cli::AddCleanConfigOption(app, &req.preprocess);
  app.add_option("--point", point, "Point A: map (the MAP point, default) or observed (the model's start: "
                                   "observations and prior means)")
      ->check(CLI::IsMember({"map", "observed"}));
  app.add_option("--points", points_file, "Evaluate the points of this file (points.json format: layout and "
                                          "points {name: [values]}) instead of A and B; writes logdensity.json only");
  app.add_option("--export", export_dir, "Output directory")->required();
  app.add_flag("-q,--quiet", quiet, "Print nothing but errors");
  cli::AddVersionFlag(app, "ste_logdensity");
  if (const int rc = cli::ParseOrExitCode(app, argc, argv); rc >= 0) return rc;
  model::ModelKind kind;
  model::FromString(model_name, &kind);
  req.model.SetKind(kind);
  {
    std::string why;
    if (!cli::ApplyEPriorOptions(e_prior_cli, &req.model, &why)) return Fail(services::kExitUsage, why);
  }
  req.model.sigma_cd = sigma_cd;
  req.model.fuel_burn = !no_fuel_burn;
  physics::FromString(thrust, &req.model.thrust_form);
  if (!aircraft::FromString(engine, &req.engine_choice)) req.engine_name = engine;
  req.inputs = inputs;
  req.sample = false;
  std::string why;
  if (const std::string bad = fit::CheckRequestValues(req); !bad.empty()) return Fail(services::kExitConfig, bad);
  if (!req.model.Validate(&why)) return Fail(services::kExitConfig, "model options: " + why);
  if (!req.preprocess.Validate(&why)) return Fail(services::kExitConfig, "preprocessing options: " + why);
  try {
    const aircraft::AircraftDatabase db = aircraft::AircraftDatabase::Builtin().WithFiles(aircraft_file, engines_file);
    req.aircraft_db = &db;
    fit::LoadResult loaded = fit::LoadFlights(req);
    for (const auto& f : loaded.flights)
      if (!f.usable) std::cerr << "ste_logdensity: skipped " << f.error << "\n";
    std::vector<fit::TypeGroup> groups = fit::GroupByType(loaded);
    if (groups.empty()) return Fail(services::kExitData, "no usable flight in the input");
    if (groups.size() > 1) return Fail(services::kExitUsage, "the inputs hold several aircraft types; give one");
    const fit::TypeGroup& g = groups.front();
    const auto t0 = std::chrono::steady_clock::now();
    fit::TypeFit tf;
    tf.typecode = g.typecode;
    tf.aircraft = fit::ResolveAircraft(g.typecode, req);
    std::vector<trajectory::FlightSeries> series;
    for (int i : g.flight_indices) series.push_back(loaded.flights[i].series);
    tf.model = model::BuildSteModel(tf.aircraft, std::move(series), req.model);
    std::vector<double> xa = tf.model.program.initial();
    double map_seconds = 0;
    bool map_converged = false;
    if (point == "map" && points_file.empty()) {
      tf.map = fit::FitMap(tf.model, req.map);
      map_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      map_converged = tf.map.converged;
      xa = tf.map.x;
    }
    const model::SteModel& m = tf.model;
    const std::vector<std::string> names = LayoutNames(m);
    io::MakeDirectories(export_dir);

    // The points: A inside its bounds, B = A + scale * sin(1.7 i + 0.3), inside too.
    std::vector<std::pair<std::string, std::vector<double>>> pts;
    if (points_file.empty()) {
      xa = Inside(m, xa, 1e-3);
      std::vector<double> xb = xa;
      for (size_t i = 0; i < xb.size(); ++i) xb[i] += PerturbScale(m, names[i]) * std::sin(1.7 * i + 0.3);
      pts = {{"A", xa}, {"B", Inside(m, xb, 1e-3)}};
    } else {
      std::ifstream in(points_file);
      if (!in) return Fail(services::kExitNoInput, "cannot read " + points_file);
      const json pj = json::parse(in);
      if (pj.at("layout").get<std::vector<std::string>>() != names)
        return Fail(services::kExitData, points_file + ": layout differs from the model's");
      for (const auto& [k, v] : pj.at("points").items()) {
        std::vector<double> x = v.get<std::vector<double>>();
        if (x.size() != names.size()) return Fail(services::kExitData, points_file + ": point " + k + " has the wrong size");
        pts.emplace_back(k, x);
      }
    }

    const json ld = LogDensityJson(m, names, pts, points_file.empty());
    if (points_file.empty()) {
      json pj;
      pj["layout"] = names;
      pj["A_source"] = point == "map" ? "MAP point moved 1e-3 of the bounded width inside its bounds"
                                      : "observations and prior means (the model's start)";
      pj["B_source"] = "A + scale_i sin(1.7 i + 0.3), scale_i 0.2 observation sigma, 0.02 mass sd, 0.002 C_D0, "
                       "0.2 of e's range; moved inside the bounds";
      pj["map_seconds"] = map_seconds;
      pj["map_converged"] = map_converged;
      for (const auto& [name, x] : pts) pj["points"][name] = x;
      io::WriteFileAtomically(export_dir + "/points.json", internal::VersionedJson(pj, 1));
      io::WriteFileAtomically(export_dir + "/model.json", internal::VersionedJson(ModelJson(req, m, names), 1));
      io::WriteFileAtomically(export_dir + "/observations.csv", ObservationsCsv(m));
    }
    io::WriteFileAtomically(export_dir + "/logdensity.json", internal::VersionedJson(ld, 1));
    if (!quiet)
      std::cout << "ste_logdensity: " << m.flights.size() << " flight(s), " << m.num_steps() << " steps, "
              << names.size() << " parameters -> " << export_dir << "\n";
    return 0;
  } catch (const io::DataError& e) {
    return Fail(services::ExitCodeFor(e), e.what());
  } catch (const std::invalid_argument& e) {
    return Fail(services::kExitConfig, e.what());
  } catch (const std::exception& e) {
    if (const std::string resource = io::ResourceFailure(e); !resource.empty()) return Fail(services::kExitOsError, resource);
    return Fail(services::kExitSoftware, std::string("internal error: ") + e.what());
  }
}
