// ste_gap: where the kinematic STE model misses real flights, which unmodelled
// effect explains it, and how far the gap shrinks once it is added. Thin front
// end over ste::gap (docs/ste_gap.md, docs/gap.md).
#include <CLI/CLI.hpp>

#include "cli_checks.h"
#include "version_and_parse.h"

#include <cmath>
#include <iostream>
#include <optional>

#include "aircraft_table_options.h"
#include "clean_config_option.h"
#include "thrust_level_options.h"
#include "ste/build_info.h"
#include "ste/fit/pipeline.h"
#include "ste/fit/request_check.h"
#include "ste/gap/diagnose.h"
#include "ste/gap/holdout.h"
#include "ste/plots/gap_plots.h"
#include "ste/gap/report.h"
#include "ste/gap/validate.h"
#include "ste/io/atomic_file.h"
#include "ste/io/errors.h"
#include "ste/io/manifest.h"
#include "ste/io/trajectory_csv.h"
#include "ste/io/output_directory.h"

namespace {

using namespace ste;

int Fail(int code, const std::string& msg) {
  std::cerr << "ste_gap: " << msg << "\n";
  return code;
}

// The options' parsed values. Defaults are the library's option structs.
struct GapCli {
  std::vector<std::string> inputs;
  std::string manifest, out_dir, type_override, effects, aircraft_file, engines_file;
  bool quiet = false, validate = false, no_fuel_burn = false, plots = false, holdout = false, force = false;
  int holdout_folds = gap::HoldoutOptions().folds;
  gap::GapOptions go;
  gap::ValidateOptions vo;
  fit::FitRequest req;
  cli::ThrustLevelCli thrust_cli;
};

void AddOptions(CLI::App& app, GapCli* c) {
  fit::FitRequest& req = c->req;
  gap::GapOptions& go = c->go;
  gap::ValidateOptions& vo = c->vo;
  app.add_option("inputs", c->inputs, "Trajectory CSV files, directories or manifests");
  app.add_option("--manifest", c->manifest, "Manifest CSV (columns file, typecode)");
  app.add_flag("--keep-duplicates", req.keep_duplicates,
               "Keep a flight that repeats another's climb (same icao24, overlapping windows); by default the "
               "later one in input order is skipped");
  app.add_option("--type", c->type_override, "ICAO type designator for files without a typecode column");
  app.add_option("--out", c->out_dir, "Output directory (gap.json, report.md; per type in a subfolder if several); an "
                                      "earlier run's files there that this run does not write are removed")
      ->required()
      ->check(cli::NonEmptyPath());
  app.add_flag("--force", c->force, "Write into --out even if it holds files ste_gap did not write (they are kept)");
  cli::AddAircraftTableOptions(app, &c->aircraft_file, &c->engines_file);
  cli::AddThrustLevelOptions(app, &c->thrust_cli);
  app.add_option("--effects", c->effects, "Candidate effects, comma-separated (default: all):\n" + gap::EffectVocabulary());
  app.add_option("--folds", go.folds, "Cross-validation folds over flights")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  app.add_option("--family-alpha", go.family_alpha,
                 "Family-wise false-alarm level of the in-sample likelihood-ratio tests: a candidate's drop of the sum "
                 "of squared residuals must reach the chi-square quantile 1 - alpha / candidates over the parameters "
                 "it adds (Bonferroni)")
      ->check(CLI::Range(1e-6, 0.5))
      ->capture_default_str();
  app.add_option("--held-out-alpha", go.held_out_alpha,
                 "One-sided level of each candidate's held-out score (gain / se; 0.025: score 1.96)")
      ->check(CLI::Range(1e-6, 0.49))
      ->capture_default_str();
  app.add_option("--seed", go.seed, "Seed of the reference simulation (and of --validate)")
      ->check(cli::SeedCheck())
      ->capture_default_str();
  app.add_option("--climb-floor", req.preprocess.climb_floor_ft, "Lower end of the climb window [ft]")
      ->capture_default_str();
  app.add_option("--climb-ceiling", req.preprocess.climb_ceiling_ft, "Upper end of the climb window [ft]")
      ->capture_default_str();
  cli::AddCleanConfigOption(app, &req.preprocess);
  app.add_flag("--no-fuel-burn", c->no_fuel_burn, "Base model without fuel burn (constant mass per flight)");
  app.add_flag("--validate", c->validate,
               "Blind study instead: simulate flight sets with each effect (and none), diagnose them without "
               "saying which, write the confusion matrix (validation.json, validation.md); with inputs, also "
               "the held-out check on them (as --holdout)");
  app.add_flag("--holdout", c->holdout,
               "Also the held-out check per type with >= 2 flights: effects selected and fitted on training flights, "
               "the gap measured on the withheld ones with the training C_D0, e and shared parameters fixed "
               "(holdout.json, a section of report.md)");
  app.add_option("--holdout-folds", c->holdout_folds,
                 "Folds of the held-out check (leave-one-out with no more flights than folds)")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  app.add_flag("--plots", c->plots,
               "Also write PNG plots next to report.md and link them (needs gnuplot, package gnuplot-nox): "
               "misfit_altitude.png, where.png, candidates.png");
  app.add_option("--validate-sets", vo.sets_per_effect, "Flight sets per effect in --validate")->capture_default_str();
  app.add_option("--validate-flights", vo.flights_per_set, "Flights per set in --validate")->capture_default_str();
  app.add_option("--validate-types", vo.types, "Aircraft types in --validate (built-in types, comma- or space-separated)")
      ->delimiter(',')
      ->check(CLI::Validator(
          [](std::string& type) {
            const aircraft::AircraftDatabase& db = aircraft::AircraftDatabase::Builtin();
            if (db.Has(type)) return std::string();
            std::string known;
            for (const std::string& t : db.Typecodes()) known += (known.empty() ? "" : ", ") + t;
            return "unknown aircraft type '" + type + "'; built-in types: " + known;
          },
          "TYPE"))
      ->capture_default_str();
  app.add_flag("-q,--quiet", c->quiet, "Print nothing but errors");
}

// Flights with TAS: the wind diagnosis of their groundspeed-only view
// (the same file read without its TAS column) against the measured wind.
void AddWindChecks(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
                   const fit::LoadResult& loaded, const fit::TypeGroup& g, const GapCli& c,
                   const model::ModelOptions& base, gap::GapReport* r) {
  for (size_t i = 0; i < flights.size(); ++i) {
    if (!trajectory::IsAirRelative(flights[i].airspeed_source)) continue;
    const std::string& file = loaded.flights[g.flight_indices[i]].file;
    if (file == io::kStdinName) {
      std::cerr << "ste_gap: wind check of " << io::kStdinName
                << " skipped: standard input cannot be read a second time (give the file by name)\n";
      continue;
    }
    fit::FitRequest gs_req = c.req;
    gs_req.inputs = {file};
    gs_req.type_override = g.typecode;
    gs_req.preprocess.use_tas_column = false;
    const fit::LoadResult gs = fit::LoadFlights(gs_req);
    if (gs.flights.size() != 1 || !gs.flights[0].usable) {
      std::cerr << "ste_gap: wind check of " << flights[i].file << " skipped: no groundspeed-only view ("
                << (gs.flights.empty() ? "not read" : gs.flights[0].error) << ")\n";
      continue;
    }
    if (c.go.progress) c.go.progress("wind check: " + flights[i].file + " without its TAS column");
    r->wind_checks.push_back(gap::CheckWind(ac, flights, i, gs.flights[0].series, base));
  }
}

// The one-line summary of a type's diagnosis on standard output.
void PrintSummary(const std::string& typecode, const gap::GapReport& r) {
  // Without simulated reference flights (the fitted model cannot climb)
  // there is no gap to print, only the misfit.
  if (std::isfinite(r.reference.per_step))
    std::cout << typecode << ": gap " << r.gap_before << " (reference " << r.reference.per_step << "), verdict";
  else
    std::cout << typecode << ": misfit " << r.before.per_step << " per step (no reference), verdict";
  for (const auto& v : r.verdict) std::cout << " " << v;
  std::cout << ", shrink " << static_cast<int>(100 * r.shrink + 0.5) << " %";
  if (r.verdict_basis == gap::VerdictBasis::kReferencePolar)
    std::cout << " (on the reference polar: C_D0 " << r.reference_polar.base_cd0_with_reference << " -> "
              << r.reference_polar.candidate_cd0_with_reference << " with the published prior)";
  std::cout << ", " << r.seconds << " s\n";
  for (const auto& w : r.wind_checks)
    std::cout << typecode << ": wind check " << w.file << ": fitted - measured mean " << w.mean_diff_mps
              << " m/s, RMS " << w.rms_diff_mps << " m/s (no-wind RMS " << w.zero_wind_rms_mps << ")\n";
}

// One type's diagnosis into `dir`: gap.json and report.md, with the plots and
// the held-out check when asked. Returns false when its base fit did not converge.
bool DiagnoseType(const aircraft::AircraftDatabase& db, const fit::LoadResult& loaded, const fit::TypeGroup& g,
                  const GapCli& c, const std::string& dir, io::OutputDirectory* out) {
  const auto ac = db.Find(g.typecode);
  std::vector<trajectory::FlightSeries> flights;
  for (int i : g.flight_indices) flights.push_back(loaded.flights[i].series);
  // The base model's thrust level: the calibration (default), none, or the given prior.
  const fit::ThrustLevelChoice thrust = fit::ChooseThrustLevel(ac, c.req);
  model::ModelOptions base = c.req.model;
  base.thrust_level = thrust.level;
  gap::GapReport r = gap::Diagnose(ac, flights, base, c.go);
  r.notes.insert(r.notes.begin(), "base model: " + thrust.note);
  const bool converged = r.verdict_basis != gap::VerdictBasis::kBaseFitFailed;
  if (!converged)
    std::cerr << "ste_gap: type " << g.typecode << ": the base fit did not converge (cost " << r.base.cost
              << "): no diagnosis; gap.json and report.md are written and say so\n";
  else
    AddWindChecks(ac, flights, loaded, g, c, base, &r);
  std::vector<std::string> png;
  if (c.plots) {  // an extra: a failure is reported, the diagnosis's exit code stays
    const internal::PlotResult pr = gap::WriteGapPlots(r, out->Directory(dir));
    png = pr.files;
    if (!pr.error.empty()) std::cerr << "ste_gap: plots: " << pr.error << "\n";
  }
  std::string md = gap::GapMarkdown(r, png);
  if (c.holdout && flights.size() >= 2) {
    gap::HoldoutOptions ho;
    ho.folds = c.holdout_folds;
    ho.gap = c.go;
    const gap::HoldoutResult h = gap::Holdout(ac, flights, base, ho);
    io::WriteFileAtomically(out->Path(dir + "/holdout.json"), gap::HoldoutJson(h));
    md += gap::HoldoutMarkdown(h);
    if (!c.quiet)
      std::cout << g.typecode << ": held-out gap " << h.gap_before << " -> " << h.gap_after << ", shrink "
                << static_cast<int>(std::lround(100 * h.shrink)) << " +- "
                << static_cast<int>(std::lround(100 * h.shrink_se)) << " %\n";
  } else if (c.holdout) {
    md += "\n## Held-out check\n\nOne flight: nothing to withhold.\n";
  }
  io::WriteFileAtomically(out->Path(dir + "/gap.json"), gap::GapJson(r));
  io::WriteFileAtomically(out->Path(dir + "/report.md"), md);
  if (!c.quiet) PrintSummary(g.typecode, r);
  return converged;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ste_gap: diagnose the sim-to-real gap of the kinematic STE model on ADS-B climbs: measure how far the\n"
      "flights are from flights simulated from the fitted model, locate the misfit, fit each candidate effect\n"
      "(" + gap::ToString(gap::AllEffects(), ", ") + "), score it by cross-validation\n"
      "over flights and report the effect(s) that explain the gap. Writes DIR/gap.json and DIR/report.md.\n"
      "Exit codes: 0 ok, 64 bad options, 65 bad data, 66 no input, 70 internal error or a base fit that did not\n"
      "converge (gap.json says so), 71 a resource limit, 73 cannot write (or --out\n"
      "holds files ste_gap did not write, or another run writes there), 78 config."};
  GapCli c;
  AddOptions(app, &c);
  cli::AddVersionFlag(app, "ste_gap");
  if (const int rc = cli::ParseOrExitCode(app, argc, argv); rc >= 0) return rc;
  gap::GapOptions& go = c.go;
  fit::FitRequest& req = c.req;
  try {
    if (!c.effects.empty()) go.candidates = gap::ParseEffects(c.effects);
  } catch (const std::invalid_argument& e) {
    return Fail(io::kExitUsage, std::string("--effects: ") + e.what());
  }
  if (!c.quiet) go.progress = [](const std::string& s) { std::cerr << "ste_gap: " << s << "\n"; };
  if (const std::string bad = fit::CheckRequestValues(req); !bad.empty()) return Fail(io::kExitConfig, bad);
  go.preprocess = req.preprocess;
  req.model.fuel_burn = !c.no_fuel_burn;
  req.type_override = c.type_override;
  std::optional<io::OutputDirectory> out;  // locked; written through a staging directory
  try {
    const aircraft::AircraftDatabase db = aircraft::AircraftDatabase::Builtin().WithFiles(c.aircraft_file, c.engines_file);
    std::string why;
    if (!cli::ApplyThrustLevelOptions(c.thrust_cli, &req, &why)) return Fail(io::kExitUsage, why);
    out.emplace(c.out_dir, "ste_gap", c.force);
    if (c.validate) {
      c.vo.gap = go;
      c.vo.seed = go.seed;
      const gap::ValidationResult v = gap::RunValidation(c.vo);
      io::WriteFileAtomically(out->Path(c.out_dir + "/validation.json"), gap::ValidationJson(v));
      io::WriteFileAtomically(out->Path(c.out_dir + "/validation.md"), gap::ValidationMarkdown(v));
      if (!c.quiet) std::cout << gap::ValidationMarkdown(v);
      if (c.inputs.empty() && c.manifest.empty()) {
        out->Commit();
        return 0;
      }
      c.holdout = true;  // inputs given: the held-out check on them too
    }
    req.inputs = c.inputs;
    if (!c.manifest.empty()) req.inputs.push_back(c.manifest);
    if (req.inputs.empty()) return Fail(io::kExitUsage, "no input files (see --help)");
    fit::LoadResult loaded = fit::LoadFlights(req);
    int first_error = 0;
    for (const auto& f : loaded.flights)
      if (!f.usable) {
        std::cerr << "ste_gap: skipped " << f.error << "\n";
        if (!first_error) first_error = f.exit_code;
      }
    const auto groups = fit::GroupByType(loaded);
    if (groups.empty()) return Fail(first_error ? first_error : io::kExitData, "no usable flight in the input");
    int failed = 0, failed_fits = 0;
    for (const auto& g : groups) {
      const std::string dir = groups.size() > 1 ? c.out_dir + "/" + g.typecode : c.out_dir;
      try {
        if (!DiagnoseType(db, loaded, g, c, dir, &*out)) ++failed_fits;
      } catch (const aircraft::UnknownAircraftError& e) {
        ++failed;
        std::cerr << "ste_gap: type " << g.typecode << ": " << e.what() << "\n";
      } catch (const std::invalid_argument& e) {
        ++failed;
        std::cerr << "ste_gap: type " << g.typecode << ": " << e.what() << "\n";
      }
    }
    out->Commit();
    if (failed) return io::kExitConfig;
    return failed_fits ? io::kExitSoftware : 0;
  } catch (const io::DataError& e) {
    return Fail(e.exit_code(), out ? out->Shown(e.what()) : std::string(e.what()));
  } catch (const std::exception& e) {
    if (const std::string resource = io::ResourceFailure(e); !resource.empty()) return Fail(io::kExitOsError, resource);
    return Fail(io::kExitSoftware, std::string("internal error: ") + e.what());
  }
}
