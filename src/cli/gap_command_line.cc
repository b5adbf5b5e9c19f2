// ste_gap's options: declared with CLI11, read into the run, validated.
// Defaults are the library's option structs.
#include "ste/cli/gap_command_line.h"

#include <CLI/CLI.hpp>

#include "aircraft_table_options.h"
#include "clean_config_option.h"
#include "cli_checks.h"
#include "fuel_flow_option.h"
#include "thrust_level_options.h"
#include "version_and_parse.h"
#include "ste/fit/request_check.h"
#include "ste/gap/effects.h"
#include "ste/io/errors.h"
#include "ste/services/exit_codes.h"

namespace ste::cli {
namespace {

// The options' parsed values: the run itself, and what is applied to it
// before it starts. Defaults are the library's option structs.
struct GapCli {
  services::GapRun run;
  std::string type_override, effects;
  bool no_fuel_burn = false;
  ThrustLevelCli thrust_cli;
};

void AddOptions(CLI::App& app, GapCli* c) {
  services::GapRun& run = c->run;
  fit::FitRequest& req = run.req;
  gap::GapOptions& go = run.go;
  gap::ValidateOptions& vo = run.vo;
  app.add_option("inputs", run.inputs, "Trajectory CSV files, directories or manifests");
  app.add_option("--manifest", run.manifest, "Manifest CSV (columns file, typecode)");
  app.add_flag("--keep-duplicates", req.keep_duplicates,
               "Keep a flight that repeats another's climb (same icao24, overlapping windows); by default the "
               "later one in input order is skipped");
  app.add_option("--type", c->type_override, "ICAO type designator for files without a typecode column");
  app.add_option("--out", run.out_dir, "Output directory (gap.json, report.md; per type in a subfolder if several); an "
                                      "earlier run's files there that this run does not write are removed")
      ->required()
      ->check(NonEmptyPath());
  app.add_flag("--force", run.force, "Write into --out even if it holds files ste_gap did not write (they are kept)");
  AddAircraftTableOptions(app, &run.aircraft_file, &run.engines_file);
  AddThrustLevelOptions(app, &c->thrust_cli);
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
      ->check(SeedCheck())
      ->capture_default_str();
  app.add_option("--climb-floor", req.preprocess.climb_floor_ft, "Lower end of the climb window [ft]")
      ->capture_default_str();
  app.add_option("--climb-ceiling", req.preprocess.climb_ceiling_ft, "Upper end of the climb window [ft]")
      ->capture_default_str();
  AddCleanConfigOption(app, &req.preprocess);
  AddFuelFlowOption(app, &req);
  app.add_flag("--no-fuel-burn", c->no_fuel_burn, "Base model without fuel burn (constant mass per flight)");
  app.add_flag("--validate", run.validate,
               "Blind study instead: simulate flight sets with each effect (and none), diagnose them without "
               "saying which, write the confusion matrix (validation.json, validation.md); with inputs, also "
               "the held-out check on them (as --holdout)");
  app.add_flag("--holdout", run.holdout,
               "Also the held-out check per type with >= 2 flights: effects selected and fitted on training flights, "
               "the gap measured on the withheld ones with the training C_D0, e and shared parameters fixed "
               "(holdout.json, a section of report.md)");
  app.add_option("--holdout-folds", run.holdout_folds,
                 "Folds of the held-out check (leave-one-out with no more flights than folds)")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  app.add_flag("--plots", run.plots,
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
  app.add_flag("-q,--quiet", run.quiet, "Print nothing but errors");
}

}  // namespace


GapCommandLine ParseGapCommandLine(const std::vector<std::string>& args, bool inputs_in_memory) {
  GapCommandLine result;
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
  AddVersionFlag(app, "ste_gap");
  if (const int rc = ParseOrExitCode(app, args, &result.message); rc >= 0) {
    result.exit_code = rc;
    return result;
  }
  auto fail = [&result](int code, const std::string& why) {
    result.exit_code = code;
    result.message = "ste_gap: " + why + "\n";
    return result;
  };
  services::GapRun& run = c.run;
  try {
    if (!c.effects.empty()) run.go.candidates = gap::ParseEffects(c.effects);
  } catch (const std::invalid_argument& e) {
    return fail(services::kExitUsage, std::string("--effects: ") + e.what());
  }
  if (const std::string bad = fit::CheckRequestValues(run.req); !bad.empty()) return fail(services::kExitConfig, bad);
  run.req.model.fuel_burn = !c.no_fuel_burn;
  run.req.type_override = c.type_override;
  try {
    std::string why;
    if (!ApplyThrustLevelOptions(c.thrust_cli, &run.req, &why)) return fail(services::kExitUsage, why);
    run.calibration_table = c.thrust_cli.table;  // the table its request points to, kept alive by the run
  } catch (const io::DataError& e) {  // a calibration file that cannot be read
    return fail(services::ExitCodeFor(e), e.what());
  }
  run.inputs_in_memory = inputs_in_memory;
  result.run = std::move(run);
  return result;
}

}  // namespace ste::cli
