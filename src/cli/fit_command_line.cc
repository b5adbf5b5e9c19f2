// ste_fit's options: declared with CLI11, read into the request, validated.
// Defaults are the library's (the option structs' default values), never
// repeated here.
#include "ste/cli/fit_command_line.h"

#include <CLI/CLI.hpp>

#include "aircraft_table_options.h"
#include "clean_config_option.h"
#include "cli_checks.h"
#include "e_prior_option.h"
#include "fuel_flow_option.h"
#include "thrust_level_options.h"
#include "version_and_parse.h"
#include "ste/build_info.h"
#include "ste/fit/pipeline.h"
#include "ste/fit/request_check.h"
#include "ste/io/errors.h"
#include "ste/services/exit_codes.h"

namespace ste::cli {
namespace {

// Defaults are the library's (the option structs' default values), never repeated here.
struct CliOptions {
  std::vector<std::string> inputs;
  std::string model = model::ToString(model::ModelOptions().kind);
  std::string mass_model;
  std::string engine = aircraft::ToString(fit::FitRequest().engine_choice);
  std::string thrust = physics::ToString(model::ModelOptions().thrust_form);
  std::string global_start = fit::ToString(fit::MapOptions().global_start);
  std::vector<std::string> columns, units;
  double sigma_cd = model::ModelOptions().sigma_cd;
  bool estimate_sigma_cd = false;
  bool map_only = false;
  bool no_fuel_burn = false, no_state_normaliser = false, ignore_recorded_mass = false, no_wind_shear = false;
  std::string sampler = mcmc::ToString(mcmc::SamplerOptions().algorithm);
  std::string metric = mcmc::ToString(mcmc::SamplerOptions().metric);
  std::string integrator = mcmc::ToString(mcmc::SamplerOptions().integrator);
  unsigned long long max_file_mb = io::kDefaultMaxFileBytes >> 20;
  std::string phases = "climb";
};

// The options' parsed values: the CLI's own, the request's, and the two option groups shared with other tools.
struct ParsedOptions {
  CliOptions cli;
  services::FitRun run;  // the run's own fields (outputs, tables, jobs); its request is req, set after validation
  fit::FitRequest req;
  cli::ThrustLevelCli thrust_cli;
  cli::EPriorCli e_prior_cli;
};

// Inputs, outputs and the aircraft tables.
void AddInputOutputOptions(CLI::App& app, ParsedOptions* p) {
  CliOptions& cli = p->cli;
  services::FitRun& run = p->run;
  fit::FitRequest& req = p->req;
  app.add_option("inputs", cli.inputs, "Trajectory CSV files, directories or manifests");
  app.add_option("--manifest", run.manifest, "Manifest CSV (columns file, typecode; paths relative to it)");
  app.add_flag("--allow-outside-manifest", req.allow_outside_manifest,
               "Let manifests name absolute paths and paths outside their folder (refused by default)");
  app.add_option("--max-file-mb", cli.max_file_mb, "Largest input file read [MiB], default 1024")
      ->check(CLI::Range(1ULL, 1ULL << 24));
  app.add_flag("--keep-duplicates", req.keep_duplicates,
               "Keep a flight that repeats another's climb (same icao24, overlapping windows); by default the "
               "later one in input order is skipped");
  app.add_option("--type", req.type_override, "ICAO type designator for files without a typecode column (forces it)");
  app.add_option("--out", run.out_dir, "Output directory: summary.json and steps.csv (per type in a subfolder if several); "
                                       "an earlier run's files there that this run does not write are removed")
      ->check(cli::NonEmptyPath());
  app.add_flag("--force", run.force, "Write into --out even if it holds files ste_fit did not write (they are kept)");
  cli::AddAircraftTableOptions(app, &run.aircraft_file, &run.engines_file);
  cli::AddThrustLevelOptions(app, &p->thrust_cli);
  app.add_option("--write-thrust-calibration", run.write_calibration,
                 "Also write FILE: a calibration record (the columns of data/thrust_calibration.csv) per type whose "
                 "flights include one with a recorded mass, from the fitted thrust level (posterior, else MAP)");
  app.add_option("--export-openap", run.export_openap, "Also write the fitted clean polar of each type as DIR/<type>.yml "
                                                       "in OpenAP's drag-polar layout (posterior or MAP, sd as comments)");
}

// The model, its priors, the preprocessing and how the input's columns are read.
void AddModelOptions(CLI::App& app, ParsedOptions* p) {
  CliOptions& cli = p->cli;
  fit::FitRequest& req = p->req;
  app.add_option("--model", cli.model, "Model: kinematic (latent trajectory, per-flight mass) or paper "
                                       "(Sun et al. 2018 as printed)")
      ->check(CLI::IsMember({"kinematic", "paper"}))
      ->capture_default_str();
  app.add_option("--mass-model", cli.mass_model, "Override the model's mass structure: per-step, per-flight, tied")
      ->check(CLI::IsMember({"per-step", "per-flight", "tied"}));
  app.add_option("--mass-within-sd", req.model.mass_within_sd_kg, "Within-flight mass sd for --mass-model tied [kg]");
  app.add_flag("--no-fuel-burn", cli.no_fuel_burn, "Kinematic model: constant mass within a flight");
  app.add_flag("--no-wind-shear", cli.no_wind_shear,
               "With TAS and groundspeed: leave the along-track wind's rate d(groundspeed - TAS)/dt out of the "
               "energy balance's acceleration (by default it is in: the inertial acceleration)");
  app.add_flag("--ignore-recorded-mass", cli.ignore_recorded_mass,
               "Do not use a file's mass column as an observation of the flight's mass (compare only)");
  cli::AddFuelFlowOption(app, &req);
  app.add_option("--recorded-mass-sd", req.model.recorded_mass_rel_sd,
                 "Relative sd of a recorded mass (mass column) as an observation of the flight's mass")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.5));
  app.add_flag("--no-state-normaliser", cli.no_state_normaliser,
               "Kinematic model: leave out the mass-dependent normaliser of the trajectory prior (biases masses "
               "low and C_D0 high; for comparison, see docs/model.md)");
  app.add_option("--engine", cli.engine, "Engine: default (OpenAP's default), max-thrust (the paper's choice) or an "
                                         "engine name from data/engines.csv")
      ->capture_default_str();
  app.add_option("--thrust-form", cli.thrust, "Thrust model form: smooth (differentiable) or exact (OpenAP)")
      ->check(CLI::IsMember({"smooth", "exact"}))
      ->capture_default_str();
  app.add_option("--sigma-cd", cli.sigma_cd, "Noise of Delta C_D (dimensionless)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--estimate-sigma-cd", cli.estimate_sigma_cd, "Profile sigma_cd in the MAP (RMS of Delta C_D)");
  app.add_option("--cd0-prior", req.model.cd0_prior_mean, "Prior mean of C_D0")->capture_default_str();
  app.add_option("--cd0-prior-sd", req.model.cd0_prior_sd, "Prior sd of C_D0")->capture_default_str();
  cli::AddEPriorOptions(app, &req.model, &p->e_prior_cli);
  app.add_option("--dT", req.model.dT_K, "ISA temperature deviation assumed without temperature data [K]")
      ->capture_default_str();
  app.add_option("--phases", cli.phases,
                 "Phases of each flight to fit, comma-separated: climb (the 3,000-10,000 ft window), climb-high "
                 "(above 10,000 ft to the top of climb), descent (above 10,000 ft, idle thrust), descent-low "
                 "(10,000-3,000 ft, idle thrust). Other than climb alone, each file is cut into its phases and "
                 "the segments of one flight share its mass (docs/model.md, \"Whole flights\")")
      ->capture_default_str();
  app.add_option("--idle-thrust-sd", req.model.idle_thrust.log_sd,
                 "Prior sd of log f_idle, the idle descents' thrust level (T = f_idle x 7 % of take-off thrust); "
                 "0 holds it at 1")
      ->check(CLI::Range(0.0, 2.0))
      ->capture_default_str();
  app.add_option("--climb-floor", req.preprocess.climb_floor_ft, "Lower end of the climb window [ft]")
      ->capture_default_str();
  app.add_option("--climb-ceiling", req.preprocess.climb_ceiling_ft, "Upper end of the climb window [ft]")
      ->capture_default_str();
  cli::AddCleanConfigOption(app, &req.preprocess);
  app.add_option("--grid-step", req.preprocess.grid_step_s, "Resampling step [s]; 0 = the median sampling interval")
      ->capture_default_str();
  app.add_option("--smoothing-window", req.preprocess.smoothing_window_s, "Local-polynomial window [s]")
      ->capture_default_str();
  app.add_option("--column", cli.columns, "Map a column: NAME=HEADER (e.g. altitude=ALT_STD_FT); repeatable")
      ->allow_extra_args(false)
      ->check(cli::NameValueCheck());
  app.add_option("--unit", cli.units, "Unit of a column: NAME=UNIT (e.g. altitude=m, groundspeed=km/h); repeatable")
      ->allow_extra_args(false)
      ->check(cli::NameValueCheck());
}

// The MAP solve, the sampler, and what the run prints and plots.
void AddRunOptions(CLI::App& app, ParsedOptions* p) {
  CliOptions& cli = p->cli;
  services::FitRun& run = p->run;
  fit::FitRequest& req = p->req;
  app.add_option("--global-start", cli.global_start, "NLopt global start after the local solve: auto (always up to "
                                                     "20,000 steps, beyond only if the local solve fails or C_D0 ends "
                                                     "on 0), always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();
  app.add_option("--max-iterations", req.map.max_iterations, "Ceres iterations")->capture_default_str();
  app.add_option("--threads", req.map.threads, "Threads for one Ceres solve")->capture_default_str();
  app.add_option("--jobs", run.jobs, "Types whose MAP points are found in parallel; 0 = one per core")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  app.add_flag("--map-only", cli.map_only, "Stop after the MAP point (Laplace uncertainty only)");
  app.add_flag("--plots", run.plots, "Also write PNG plots into --out (needs gnuplot, package gnuplot-nox): "
                                     "trace_density, joint_cd0_k, mass, drag_polar, residuals; a plot failure "
                                     "is reported on stderr and does not change the exit code");
  app.add_option("--sampler", cli.sampler, "Posterior sampler: nuts or metropolis")
      ->check(CLI::IsMember({"nuts", "metropolis"}))
      ->capture_default_str();
  app.add_option("--chains", req.sampler.chains, "Chains")->check(CLI::Range(1, 256))->capture_default_str();
  app.add_option("--warmup", req.sampler.warmup, "Warm-up iterations per chain")
      ->check(CLI::Range(0, 10000000))
      ->capture_default_str();
  app.add_option("--draws", req.sampler.draws, "Kept draws per chain")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  app.add_option("--seed", req.sampler.seed, "Random seed (same seed, same draws, whatever the chain and gradient threads; --threads > 1 only to solver tolerance)")
      ->check(cli::SeedCheck())
      ->capture_default_str();
  app.add_option("--target-accept", req.sampler.target_accept, "NUTS target acceptance")
      ->check(CLI::Range(0.05, 0.999))
      ->capture_default_str();
  app.add_option("--max-depth", req.sampler.max_depth, "NUTS maximum tree depth")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  app.add_option("--metric", cli.metric, "NUTS metric: diag_e (or diag) or dense_e (or dense)")
      ->check(CLI::IsMember({"diag", "dense", "diag_e", "dense_e"}))
      ->capture_default_str();
  app.add_option("--integrator", cli.integrator,
                 "NUTS integrator: split (split HMC around the Laplace approximation, which the posterior "
                 "is sampled in; diag metric only) or leapfrog (the plain one, with the diagonal metric "
                 "learnt in Stan's windows)")
      ->check(CLI::IsMember({"leapfrog", "split"}))
      ->capture_default_str();
  app.add_option("--gradient-threads", req.sampler.gradient_threads,
                 "Threads inside each chain's gradient (kinematic model, blocks of 2,048 steps); "
                 "draws do not depend on it")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--sampler-threads", req.sampler.threads, "Threads for the chains; 0 = one per chain, sharing the cores")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  app.add_flag("-q,--quiet", run.quiet, "Print nothing but errors");
}

// The options' values into the request, each validated: "" if all are
// usable, else the message, with its exit code in *code.
std::string ApplyOptions(ParsedOptions* p, bool inputs_in_memory, int* code) {
  const CliOptions& cli = p->cli;
  const services::FitRun& run = p->run;
  fit::FitRequest& req = p->req;
  *code = services::kExitUsage;
  model::ModelKind kind;
  model::FromString(cli.model, &kind);
  req.model.SetKind(kind);
  if (!cli.mass_model.empty()) model::FromString(cli.mass_model, &req.model.mass_model);
  std::string why;
  if (!cli::ApplyEPriorOptions(p->e_prior_cli, &req.model, &why)) return why;
  if (!fit::ParsePhases(cli.phases, &req.phases, &why)) return "--phases " + cli.phases + ": " + why;
  if (req.whole_flight() && kind != model::ModelKind::kKinematic) return "--phases other than climb needs --model kinematic";
  req.model.sigma_cd = cli.sigma_cd;
  req.model.estimate_sigma_cd = cli.estimate_sigma_cd;
  req.model.fuel_burn = !cli.no_fuel_burn;
  req.model.use_recorded_mass = !cli.ignore_recorded_mass;
  req.preprocess.wind_shear_from_groundspeed = !cli.no_wind_shear;
  req.model.state_prior_normaliser = !cli.no_state_normaliser;
  req.sample = !cli.map_only;
  mcmc::FromString(cli.sampler, &req.sampler.algorithm);
  mcmc::FromString(cli.metric, &req.sampler.metric);
  mcmc::FromString(cli.integrator, &req.sampler.integrator);
  if (req.sampler.integrator == mcmc::SamplerOptions::kGaussianSplit && req.sampler.metric == mcmc::SamplerOptions::kDense)
    return "--integrator split needs --metric diag";
  physics::FromString(cli.thrust, &req.model.thrust_form);
  fit::FromString(cli.global_start, &req.map.global_start);
  if (!aircraft::FromString(cli.engine, &req.engine_choice)) req.engine_name = cli.engine;
  for (const auto& c : cli.columns)
    if (!req.csv.AddColumnSpec(c, &why)) return "--column " + c + ": " + why;
  for (const auto& u : cli.units)
    if (!req.csv.AddUnitSpec(u, &why)) return "--unit " + u + ": " + why;
  if (!req.csv.Validate(&why)) return why;
  *code = services::kExitConfig;
  if (const std::string bad = fit::CheckRequestValues(req); !bad.empty()) return bad;
  req.csv.max_file_bytes = cli.max_file_mb << 20;
  if (!req.model.Validate(&why)) return "model options: " + why;
  if (!req.map.Validate(&why)) return "solver options: " + why;
  if (!req.preprocess.Validate(&why)) return "preprocessing options: " + why;
  if (!req.sampler.Validate(&why)) return "sampler options: " + why;
  *code = services::kExitUsage;
  req.inputs = cli.inputs;
  if (!run.manifest.empty()) req.inputs.push_back(run.manifest);
  if (req.inputs.empty() && !inputs_in_memory) return "no input files (see --help)";
  if (run.plots && run.out_dir.empty()) return "--plots needs --out DIR (where the PNGs go)";
  return "";
}

}  // namespace


FitCommandLine ParseFitCommandLine(const std::vector<std::string>& args, bool inputs_in_memory) {
  FitCommandLine result;
  ParsedOptions p;
  CLI::App app{"ste_fit " STE_VERSION
               ": estimate the drag polar C_D = C_D0 + k C_L^2 (k = 1/(pi A e)) and the masses of one or more\n"
               "aircraft types from ADS-B climbs with the stochastic total-energy (STE) model.\n"
               "Inputs: trajectory CSV files (traffic/OpenSky export), directories of them, or a manifest CSV\n"
               "with a `file` column. Flights are grouped by type and each type is fitted jointly."};
  AddInputOutputOptions(app, &p);
  AddModelOptions(app, &p);
  AddRunOptions(app, &p);
  AddVersionFlag(app, "ste_fit");
  auto fail = [&result](int code, const std::string& why) {
    result.exit_code = code;
    result.message = "ste_fit: " + why + "\n";
    return result;
  };
  if (const int rc = ParseOrExitCode(app, args, &result.message); rc >= 0) {
    result.exit_code = rc;
    return result;
  }
  int code = 0;
  if (const std::string bad = ApplyOptions(&p, inputs_in_memory, &code); !bad.empty()) return fail(code, bad);
  services::FitRun& run = p.run;
  run.req = p.req;
  run.command_line = "ste_fit";
  for (const std::string& a : args) run.command_line += " " + a;
  try {
    std::string why;
    if (!ApplyThrustLevelOptions(p.thrust_cli, &run.req, &why)) return fail(services::kExitUsage, why);
    run.calibration_table = p.thrust_cli.table;  // the table its request points to, kept alive by the run
  } catch (const io::DataError& e) {  // a calibration file that cannot be read
    return fail(services::ExitCodeFor(e), e.what());
  }
  result.run = std::move(run);
  return result;
}

}  // namespace ste::cli
