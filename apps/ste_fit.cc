// ste_fit: drag polar (C_D0, e, k) and masses of an aircraft type from ADS-B
// climbs, with the stochastic total-energy model. Thin front end: parse,
// validate, call the library, print, return an exit code (docs/reliability.md).
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <set>

#include "aircraft_table_options.h"
#include "clean_config_option.h"
#include "e_prior_option.h"
#include "thrust_level_options.h"
#include "ste/build_info.h"
#include "ste/fit/openap_export.h"
#include "cli_checks.h"
#include "version_and_parse.h"
#include "ste/fit/phase_table.h"
#include "ste/fit/pipeline.h"
#include "ste/plots/fit_plots.h"
#include "ste/fit/polar_comparison.h"
#include "ste/fit/report.h"
#include "ste/fit/thrust_calibration_record.h"
#include "ste/fit/request_check.h"
#include "ste/io/atomic_file.h"
#include "ste/io/errors.h"
#include "ste/io/manifest.h"
#include "ste/io/output_directory.h"
#include "ste/io/progress.h"

namespace {

using namespace ste;

// Defaults are the library's (the option structs' default values), never repeated here.
struct CliOptions {
  std::vector<std::string> inputs;
  std::string manifest;
  std::string out_dir;
  std::string model = model::ToString(model::ModelOptions().kind);
  std::string mass_model;
  std::string engine = aircraft::ToString(fit::FitRequest().engine_choice);
  std::string thrust = physics::ToString(model::ModelOptions().thrust_form);
  std::string global_start = fit::ToString(fit::MapOptions().global_start);
  std::vector<std::string> columns, units;
  double sigma_cd = model::ModelOptions().sigma_cd;
  bool estimate_sigma_cd = false;
  bool map_only = false;
  bool plots = false;
  bool quiet = false;
  bool no_fuel_burn = false, no_state_normaliser = false, ignore_recorded_mass = false, no_wind_shear = false;
  std::string sampler = mcmc::ToString(mcmc::SamplerOptions().algorithm);
  std::string metric = mcmc::ToString(mcmc::SamplerOptions().metric);
  std::string integrator = mcmc::ToString(mcmc::SamplerOptions().integrator);
  int jobs = 0;
  bool force = false;
  std::string aircraft_file, engines_file, export_openap, write_calibration;
  unsigned long long max_file_mb = io::kDefaultMaxFileBytes >> 20;
};

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

int Fail(int code, const std::string& msg) {
  std::cerr << "ste_fit: " << msg << "\n";
  return code;
}

// The options' parsed values: the CLI's own, the request's, and the two option groups shared with other tools.
struct ParsedOptions {
  CliOptions cli;
  fit::FitRequest req;
  cli::ThrustLevelCli thrust_cli;
  cli::EPriorCli e_prior_cli;
};

// Inputs, outputs and the aircraft tables.
void AddInputOutputOptions(CLI::App& app, ParsedOptions* p) {
  CliOptions& cli = p->cli;
  fit::FitRequest& req = p->req;
  app.add_option("inputs", cli.inputs, "Trajectory CSV files, directories or manifests");
  app.add_option("--manifest", cli.manifest, "Manifest CSV (columns file, typecode; paths relative to it)");
  app.add_flag("--allow-outside-manifest", req.allow_outside_manifest,
               "Let manifests name absolute paths and paths outside their folder (refused by default)");
  app.add_option("--max-file-mb", cli.max_file_mb, "Largest input file read [MiB], default 1024")
      ->check(CLI::Range(1ULL, 1ULL << 24));
  app.add_flag("--keep-duplicates", req.keep_duplicates,
               "Keep a flight that repeats another's climb (same icao24, overlapping windows); by default the "
               "later one in input order is skipped");
  app.add_option("--type", req.type_override, "ICAO type designator for files without a typecode column (forces it)");
  app.add_option("--out", cli.out_dir, "Output directory: summary.json and steps.csv (per type in a subfolder if several); "
                                       "an earlier run's files there that this run does not write are removed")
      ->check(cli::NonEmptyPath());
  app.add_flag("--force", cli.force, "Write into --out even if it holds files ste_fit did not write (they are kept)");
  cli::AddAircraftTableOptions(app, &cli.aircraft_file, &cli.engines_file);
  cli::AddThrustLevelOptions(app, &p->thrust_cli);
  app.add_option("--write-thrust-calibration", cli.write_calibration,
                 "Also write FILE: a calibration record (the columns of data/thrust_calibration.csv) per type whose "
                 "flights include one with a recorded mass, from the fitted thrust level (posterior, else MAP)");
  app.add_option("--export-openap", cli.export_openap, "Also write the fitted clean polar of each type as DIR/<type>.yml "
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
  fit::FitRequest& req = p->req;
  app.add_option("--global-start", cli.global_start, "NLopt global start after the local solve: auto (always up to "
                                                     "20,000 steps, beyond only if the local solve fails or C_D0 ends "
                                                     "on 0), always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();
  app.add_option("--max-iterations", req.map.max_iterations, "Ceres iterations")->capture_default_str();
  app.add_option("--threads", req.map.threads, "Threads for one Ceres solve")->capture_default_str();
  app.add_option("--jobs", cli.jobs, "Types whose MAP points are found in parallel; 0 = one per core")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  app.add_flag("--map-only", cli.map_only, "Stop after the MAP point (Laplace uncertainty only)");
  app.add_flag("--plots", cli.plots, "Also write PNG plots into --out (needs gnuplot, package gnuplot-nox): "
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
  app.add_flag("-q,--quiet", cli.quiet, "Print nothing but errors");
}

// The options' values into the request, each validated: "" if all are
// usable, else the message, with its exit code in *code.
std::string ApplyOptions(ParsedOptions* p, int* code) {
  const CliOptions& cli = p->cli;
  fit::FitRequest& req = p->req;
  *code = io::kExitUsage;
  model::ModelKind kind;
  model::FromString(cli.model, &kind);
  req.model.SetKind(kind);
  if (!cli.mass_model.empty()) model::FromString(cli.mass_model, &req.model.mass_model);
  std::string why;
  if (!cli::ApplyEPriorOptions(p->e_prior_cli, &req.model, &why)) return why;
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
  *code = io::kExitConfig;
  if (const std::string bad = fit::CheckRequestValues(req); !bad.empty()) return bad;
  req.csv.max_file_bytes = cli.max_file_mb << 20;
  if (!req.model.Validate(&why)) return "model options: " + why;
  if (!req.map.Validate(&why)) return "solver options: " + why;
  if (!req.preprocess.Validate(&why)) return "preprocessing options: " + why;
  if (!req.sampler.Validate(&why)) return "sampler options: " + why;
  *code = io::kExitUsage;
  req.inputs = cli.inputs;
  if (!cli.manifest.empty()) req.inputs.push_back(cli.manifest);
  if (req.inputs.empty()) return "no input files (see --help)";
  if (cli.plots && cli.out_dir.empty()) return "--plots needs --out DIR (where the PNGs go)";
  return "";
}

// The all-phase drag-polar row of a type: the posterior if sampled, else the
// MAP; a MAP that did not converge (often the prior itself) is no polar, and
// its row has no numbers.
fit::PhaseRow DragPolarRow(const fit::TypeFit& tf, const fit::Posterior* post) {
  const int n_flights = static_cast<int>(tf.flight_indices.size());
  fit::PhaseRow row =
      post && post->draws_per_chain >= 4
          ? fit::MakePhaseRow(tf.aircraft, post->cd0.mean, post->cd0.sd, post->k.mean, post->k.sd, post->e.mean,
                              post->e.sd, n_flights, {}, "posterior")
      : tf.map.converged ? fit::MakePhaseRow(tf.aircraft, tf.map.cd0, tf.map.laplace.cd0_sd, tf.map.k,
                                             tf.map.laplace.k_sd, tf.map.e, tf.map.laplace.e_sd, n_flights, {}, "map")
                         : fit::MakePhaseRow(tf.aircraft, NAN, NAN, NAN, NAN, NAN, NAN, n_flights, {}, "failed");
  for (const auto& caveat : fit::PolarCaveats(tf, post))
    row.warning += (row.warning.empty() ? "" : "; ") + caveat;
  return row;
}

// The posterior of one type, sampled with a progress bar (stopped by `stop`).
std::unique_ptr<fit::Posterior> Sample(const fit::TypeFit& tf, const std::string& typecode,
                                       const mcmc::SamplerOptions& sampler, io::ProgressMode mode) {
  io::ProgressBar bar("ste_fit " + typecode + " sampling", sampler.chains, mode);
  const int warmup = sampler.warmup;
  auto progress = [&bar, warmup](int chain, int it, int total, mcmc::Phase) {
    bar.Update(chain, it, total, it <= warmup ? "warmup" : "sample");
  };
  auto post = std::make_unique<fit::Posterior>(fit::SamplePosterior(tf.model, tf.map, sampler, progress, &g_stop));
  bar.Finish();
  return post;
}

// An interrupted type: its draws so far are kept, and the types after it are
// written with their MAP points (found before any sampling), unsampled.
void ReportInterruption(const std::string& typecode, const fit::Posterior* post, bool sampling) {
  if (post) {
    std::cerr << "ste_fit: interrupted; the draws made so far are saved and marked incomplete";
    // chains stopped at different draws: all are cut to the shortest (equal lengths)
    std::cerr << ", every chain cut to the " << post->draws_per_chain << " draws all chains completed (completed:";
    for (int n : post->draws_completed) std::cerr << " " << n;
    std::cerr << ")\n";
  } else if (sampling) {
    std::cerr << "ste_fit: type " << typecode << ": interrupted before sampling; its MAP result is written\n";
  }
}

// One type's files in `dir`: steps, draws, summary and the plots.
void WriteTypeOutputs(const std::string& dir, const std::string& typecode, const ParsedOptions& p,
                      const fit::LoadResult& loaded, const fit::TypeFit& tf, const fit::RunInfo& run,
                      const fit::Posterior* post, io::OutputDirectory* out) {
  fit::WriteStepsCsv(tf, out->Path(dir + "/steps.csv"));
  if (post)
    for (size_t c = 0; c < post->values.size(); ++c)
      mcmc::WriteStanCsvWithConfig(out->Path(dir + "/draws_" + std::to_string(c + 1) + ".csv"),
                                   fit::PosteriorStanCsv(*post, static_cast<int>(c), "ste_" + typecode,
                                                         fit::FlightNames(tf)));
  io::WriteFileAtomically(out->Path(dir + "/summary.json"), fit::SummaryJson(p.req, loaded, tf, run, post));
  if (p.cli.plots) {  // an extra: a failure is reported, the fit's exit code stays
    const fit::PlotResult pr = fit::WritePlots(tf, post, out->Directory(dir));
    if (!p.cli.quiet)
      for (const auto& f : pr.files) std::cout << "  plot " << out->FinalPath(f) << "\n";
    if (!pr.error.empty()) std::cerr << "ste_fit: plots: " << pr.error << "\n";
  }
}

// The run's tables over all types: the drag-polar table and its comparison
// with published polars, the thrust calibration and the OpenAP export. Returns
// an exit code other than 0 when a requested table cannot be written.
int WriteRunTables(const ParsedOptions& p, const std::vector<fit::PhaseRow>& phase_rows,
                   const std::vector<aircraft::ThrustCalibration>& calibration_records,
                   const aircraft::AircraftDatabase& db, std::optional<io::OutputDirectory>& out) {
  const CliOptions& cli = p.cli;
  auto staged = [&out](const std::string& path) { return out ? out->Path(path) : path; };
  if (!cli.out_dir.empty() && !phase_rows.empty()) {
    io::WriteFileAtomically(staged(cli.out_dir + "/drag_polar_table.csv"), fit::PhaseTableCsv(phase_rows));
    io::WriteFileAtomically(staged(cli.out_dir + "/drag_polar_table.json"), fit::PhaseTableJson(phase_rows));
    const auto compared = fit::ComparePolars(phase_rows, fit::PolarReferences::Builtin());
    io::WriteFileAtomically(staged(cli.out_dir + "/drag_polar_report.md"), fit::PolarComparisonMarkdown(compared));
    io::WriteFileAtomically(staged(cli.out_dir + "/drag_polar_comparison.csv"), fit::PolarComparisonCsv(compared));
  }
  if (!cli.write_calibration.empty()) {
    if (calibration_records.empty()) {
      if (out) out->Commit();
      return Fail(io::kExitData, "--write-thrust-calibration: no type could be calibrated; " + cli.write_calibration +
                                     " not written");
    }
    io::WriteFileAtomically(staged(cli.write_calibration), aircraft::ThrustCalibrationCsv(calibration_records));
    if (!cli.quiet) std::cout << "  thrust calibration " << cli.write_calibration << "\n";
  }
  if (!cli.export_openap.empty() && !phase_rows.empty()) {
    io::MakeDirectories(out ? out->Directory(cli.export_openap) : cli.export_openap);
    for (const auto& row : phase_rows) {
      if (row.source == "failed") {
        std::cerr << "ste_fit: type " << row.typecode << ": no OpenAP drag polar written: its fit failed\n";
        continue;
      }
      const std::string path = cli.export_openap + "/" + fit::OpenapDragPolarFileName(row.typecode);
      const std::string name = db.Has(row.typecode) ? db.Find(row.typecode).name : "";
      io::WriteFileAtomically(staged(path), fit::OpenapDragPolarYaml(row, name, "ste_fit " STE_VERSION));
      if (!cli.quiet) std::cout << "  OpenAP drag polar " << path << "\n";
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const auto t0 = std::chrono::steady_clock::now();
  ParsedOptions p;
  CliOptions& cli = p.cli;
  fit::FitRequest& req = p.req;
  CLI::App app{"ste_fit " STE_VERSION
               ": estimate the drag polar C_D = C_D0 + k C_L^2 (k = 1/(pi A e)) and the masses of one or more\n"
               "aircraft types from ADS-B climbs with the stochastic total-energy (STE) model.\n"
               "Inputs: trajectory CSV files (traffic/OpenSky export), directories of them, or a manifest CSV\n"
               "with a `file` column. Flights are grouped by type and each type is fitted jointly."};
  AddInputOutputOptions(app, &p);
  AddModelOptions(app, &p);
  AddRunOptions(app, &p);
  cli::AddVersionFlag(app, "ste_fit");
  if (const int rc = cli::ParseOrExitCode(app, argc, argv); rc >= 0) return rc;

  {
    int code = 0;
    if (const std::string bad = ApplyOptions(&p, &code); !bad.empty()) return Fail(code, bad);
  }
  std::string why;
  aircraft::AircraftDatabase db;  // the built-in tables with --aircraft and --engines laid over them
  std::optional<io::OutputDirectory> out;  // --out: locked, written through a staging directory
  try {
    db = aircraft::AircraftDatabase::Builtin().WithFiles(cli.aircraft_file, cli.engines_file);
    if (!cli::ApplyThrustLevelOptions(p.thrust_cli, &req, &why)) return Fail(io::kExitUsage, why);
    if (!cli.out_dir.empty()) out.emplace(cli.out_dir, "ste_fit", cli.force);
  } catch (const io::DataError& e) {
    return Fail(e.exit_code(), e.what());
  }
  req.aircraft_db = &db;
  if (!req.type_override.empty() && !db.Has(req.type_override)) {
    try {
      db.Find(req.type_override);
    } catch (const aircraft::UnknownAircraftError& e) {
      return Fail(io::kExitConfig, e.what());
    }
  }

  // From here on SIGINT/SIGTERM stop cleanly: sampling ends at the next
  // iteration, what exists is written and marked interrupted, exit 130.
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    // --manifest names a manifest: report it as one (not as a trajectory without columns).
    if (!cli.manifest.empty() && !io::IsManifest(cli.manifest)) io::ReadManifest(cli.manifest);
    fit::LoadResult loaded = fit::LoadFlights(req);
    if (loaded.flights.empty()) {  // e.g. an empty directory: nothing to read is "no input", not bad data
      std::string args;
      for (const auto& a : req.inputs) args += (args.empty() ? "" : ", ") + a;
      for (const auto& n : loaded.notes) std::cerr << "ste_fit: " << n << "\n";
      return Fail(io::kExitNoInput, "no trajectory files found in " + args);
    }
    int first_error = 0;
    for (const auto& f : loaded.flights)
      if (f.usable && !cli.quiet) {  // input findings (units, gaps, ...) the human summary does not show
        for (const auto& w : f.series.warnings) std::cerr << "ste_fit: warning: " << f.file << ": " << w << "\n";
      } else if (!f.usable) {
        std::cerr << "ste_fit: skipped " << f.error << "\n";
        if (!first_error) first_error = f.exit_code;
      }
    std::vector<fit::TypeGroup> groups = fit::GroupByType(loaded);
    if (groups.empty()) return Fail(first_error ? first_error : io::kExitData, "no usable flight in the input");
    int failed_types = 0, last_code = 0;
    std::vector<fit::PhaseRow> phase_rows;
    std::vector<aircraft::ThrustCalibration> calibration_records;
    // MAP points of all types, several types at a time; then sampling and
    // output type by type (the chains of one type use the cores).
    const io::ProgressMode progress_mode = cli.quiet ? io::ProgressMode::kOff : io::ProgressMode::kAuto;
    io::ProgressBar map_bar("ste_fit MAP", 1, progress_mode);
    auto map_progress = [&](int done, int total, const std::string& type) {
      map_bar.Update(0, done, total, type + " done");
    };
    std::vector<fit::TypeOutcome> outcomes = fit::FitTypes(loaded, groups, req, cli.jobs, map_progress);
    map_bar.Finish();
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const auto& g = groups[gi];
      if (!outcomes[gi].ok) {
        std::cerr << "ste_fit: type " << g.typecode << ": " << outcomes[gi].error << "\n";
        ++failed_types;
        last_code = outcomes[gi].exit_code;
        continue;
      }
      fit::TypeFit& tf = outcomes[gi].fit;
      fit::RunInfo run;
      run.version = STE_VERSION;
      for (int i = 0; i < argc; ++i) run.command_line += (i ? " " : "") + std::string(argv[i]);
      run.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::unique_ptr<fit::Posterior> post;
      if (req.sample && !g_stop.load()) post = Sample(tf, g.typecode, req.sampler, progress_mode);
      run.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      run.interrupted = g_stop.load();
      if (!cli.quiet) std::cout << fit::HumanSummary(loaded, tf, post.get());
      if (out) {
        const std::string dir = groups.size() == 1 ? cli.out_dir : cli.out_dir + "/" + g.typecode;
        WriteTypeOutputs(dir, g.typecode, p, loaded, tf, run, post.get(), &*out);
      }
      if (!cli.write_calibration.empty()) {
        std::string why_not;
        if (auto rec = fit::CalibrationRecord(tf, post.get(), &why_not))
          calibration_records.push_back(*rec);
        else
          std::cerr << "ste_fit: type " << g.typecode << ": no thrust calibration record: " << why_not << "\n";
      }
      phase_rows.push_back(DragPolarRow(tf, post.get()));
      if (run.interrupted) ReportInterruption(g.typecode, post.get(), req.sample);
      if (!tf.map.converged) {
        ++failed_types;
        last_code = io::kExitSoftware;
        std::cerr << "ste_fit: type " << g.typecode << ": the MAP solve did not converge (" << tf.map.termination
                  << "); results written are marked converged=false\n";
      }
    }
    if (const int rc = WriteRunTables(p, phase_rows, calibration_records, db, out); rc != 0) return rc;
    if (out) out->Commit();
    if (g_stop.load()) return io::kExitInterrupted;
    if (failed_types) return last_code;
    return 0;
  } catch (const io::DataError& e) {
    return Fail(e.exit_code(), out ? out->Shown(e.what()) : std::string(e.what()));
  } catch (const std::invalid_argument& e) {
    return Fail(io::kExitConfig, e.what());
  } catch (const std::exception& e) {
    if (const std::string resource = io::ResourceFailure(e); !resource.empty()) return Fail(io::kExitOsError, resource);
    return Fail(io::kExitSoftware, std::string("internal error: ") + e.what());
  }
}
