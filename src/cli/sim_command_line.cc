// ste_sim's options: declared with CLI11 and bound to the run's fields, whose
// defaults are the library's.
#include "ste/cli/sim_command_line.h"

#include <CLI/CLI.hpp>

#include <ctime>
#include <sstream>
#include <string>

#include "aircraft_table_options.h"
#include "cli_checks.h"
#include "version_and_parse.h"
#include "ste/aircraft/aircraft_db.h"
#include "ste/sim/simulator.h"
#include "ste/units.h"

namespace ste::cli {
namespace {

using ste::units::kFoot_m;
using ste::units::kKnot_mps;

// A library default as --help shows it.
std::string Str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string UtcTime(double epoch_s) {
  const std::time_t t = static_cast<std::time_t>(epoch_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

// The options' parsed values: the run. Defaults are the library's: the option
// structs' default values, bound directly.
using SimCli = services::SimRun;

void AddOptions(CLI::App& app, SimCli* c) {
  sim::FleetOptions& fo = c->fo;
  sim::SimOptions& so = fo.base;
  std::string &type = c->type, &engine_s = c->engine_s, &out_dir = c->out_dir, &mass_range_s = c->mass_range_s;
  double &cd0 = c->cd0, &e = c->e;
  bool &no_quantise = c->no_quantise, &no_noise = c->no_noise, &fixed_schedule = c->fixed_schedule,
       &force = c->force, &quiet = c->quiet;
  std::vector<std::string>& effect_specs = c->effect_specs;
  const model::ModelOptions fit_defaults;
  app.add_option("--type", type, "ICAO aircraft type designator, e.g. B744")->required();
  app.add_option("--flights", fo.n_flights, "number of flights (1-100000)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", fo.seed, "random seed; flight i is the same whatever --flights")
      ->capture_default_str()
      ->check(SeedCheck());
  app.add_option("--cd0", cd0, "true zero-lift drag coefficient C_D0 [-] (default: the type's OpenAP value, else 0.02)");
  std::ostringstream e_help;
  e_help << "true Oswald factor e [-] (default: the centre of ste_fit's default prior of e, "
         << fit_defaults.EPriorText() << ", so that a default fit can recover it)";
  app.add_option("--e", e, e_help.str())->capture_default_str();
  app.add_option("--mass-range", mass_range_s,
                 "initial mass range MIN,MAX [kg], uniform (default: OEW + [0.3, 0.8] (MTOW - OEW))");
  app.add_option("--engine", engine_s, "engine choice: default (OpenAP's) or max-thrust")->capture_default_str();
  app.add_option("--dT", so.dT_K, "ISA temperature deviation of the day [K]")->capture_default_str();
  app.add_option("--thrust-factor", so.thrust_factor, "normal climb thrust as a fraction of max climb thrust [-]")
      ->capture_default_str();
  app.add_option("--cd-noise", so.cd_noise_sd,
                 "sd of noise on the drag coefficient [-], drawn every --cd-noise-interval and held (the Delta C_D "
                 "noise the STE model assumes; for calibration studies; 0-0.05)")
      ->capture_default_str();
  app.add_option("--cd-noise-interval", so.cd_noise_interval_s, "interval of the drag-coefficient noise [s], 0.001-3600")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 3600.0));
  app.add_option("--start-alt", so.start_alt_ft, "start pressure altitude [ft]")->capture_default_str();
  app.add_option("--end-alt", so.end_alt_ft, "end pressure altitude [ft]")->capture_default_str();
  // Observation intervals between a tenth of a second (faster than any ADS-B feed) and a minute.
  app.add_option("--obs-interval", so.obs_interval_s, "mean ADS-B update interval [s], 0.1-60")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 60.0));
  app.add_option("--jitter", so.obs.interval_jitter_s, "update interval jitter, uniform +- [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 60.0));
  app.add_option("--gap-probability", so.obs.gap_probability,
                 "probability of a " + Str(so.obs.gap_min_s) + "-" + Str(so.obs.gap_max_s) +
                     " s gap after each update [-]")
      ->capture_default_str();
  // A millisecond is a hundredth of the default step (the dynamics change over seconds); a
  // finer step only multiplies the work without bound.
  app.add_option("--dt", so.integration_dt_s, "integration step [s], 0.001-1")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 1.0));
  app.add_option("--spacing", fo.flight_spacing_s,
                 "time between flight starts [s] (flight 0 starts " + UtcTime(so.start_epoch_s) + ")")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e7));
  const sim::WholeFlightOptions wf;
  app.add_flag("--whole-flight", fo.whole_flight,
               "simulate whole flights: the climb to --cruise-alt, a cruise and an idle descent to --descent-end-alt "
               "(for ste_fit --phases; --end-alt is then unused)");
  app.add_option("--cruise-alt", fo.whole.cruise_alt_ft, "whole flights: cruise pressure altitude [ft]")
      ->capture_default_str()
      ->check(CLI::Range(12000.0, 45000.0));
  app.add_option("--cruise-s", fo.whole.cruise_s, "whole flights: cruise duration [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--descent-cas", fo.whole.descent_cas_kt,
                 "whole flights: CAS of the idle descent, reached at the cruise Mach [kt]")
      ->capture_default_str()
      ->check(CLI::Range(200.0, 360.0));
  app.add_option("--descent-end-alt", fo.whole.end_alt_ft, "whole flights: pressure altitude the descent ends at [ft]")
      ->capture_default_str()
      ->check(CLI::Range(1500.0, 40000.0));
  app.add_option("--idle-thrust", fo.whole.idle_thrust_level,
                 "whole flights: idle thrust as a multiple of OpenAP's (7 % of the take-off formula)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 5.0));
  app.add_option("--level-off-rate", fo.whole.level_off_rate_fpm,
                 "whole flights: a climb that falls below this rate above 12,000 ft (holding its speed) levels off "
                 "and cruises there, 300 being a jet's ceiling [ft/min]; 0: it must reach --cruise-alt")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3000.0));
  app.add_flag("--tas", so.obs.tas, "add a Mode-S-like TAS column [kt, 1 kt steps]");
  app.add_flag("--temperature", so.obs.temperature, "add a static air temperature column [K, 0.25 K steps]");
  app.add_flag("--roll", so.obs.roll, "add a roll angle column [deg, 45/256 deg steps, no noise]");
  app.add_flag("--no-quantise", no_quantise, "report values unrounded (noise still added)");
  app.add_flag("--no-noise", no_noise, "no observation noise (quantisation still applies)");
  app.add_flag("--fixed-schedule", fixed_schedule,
               "every flight flies the default speed schedule (" + sim::SpeedSchedule::Default().Describe() +
                   ") instead of a randomised one");
  const sim::Effects ef;
  app.add_option("--effect", effect_specs,
                 "unmodelled effect NAME=VALUE[,KEY=VALUE...], repeatable:\n"
                 "  wind=KT         tailwind at " + Str(ef.wind_ref_alt_m / kFoot_m) +
                     " ft, linear in altitude (keys ref_ft, inertia=0|1)\n"
                 "  temperature=K   extra ISA deviation (density, Mach, thrust)\n"
                 "  derate=FRAC     thrust reduction, 0.1 = 90 % climb thrust\n"
                 "  thrust=FACTOR   thrust level against the model, 1.15 = 115 % of maximum-climb thrust\n"
                 "  bank=DEG        one coordinated turn (keys duration [s, " + Str(ef.bank_duration_s) +
                     "], roll_rate [deg/s, " + Str(ef.bank_roll_rate_radps / units::kDeg_rad) + "])\n"
                 "  config=DCD0     flaps below " + Str(ef.config_retract_alt_m / kFoot_m) +
                     " ft add DCD0 to C_D0 (keys alt_ft, k = factor on k)\n"
                 "  fuelburn=MULT   mass falls at MULT x ICAO climb-out fuel flow x thrust ratio\n"
                 "  lag=S           velocity stream S seconds late (key stream=velocity|vertical_rate|\n"
                 "                  groundspeed|altitude)");
  app.add_option("--out", out_dir, "output directory (created if missing); an earlier run's files there that this "
                                   "run does not write are removed")
      ->required()
      ->check(NonEmptyPath());
  app.add_flag("--force", force, "write into --out even if it holds files ste_sim did not write (they are kept)");
  AddAircraftTableOptions(app, &c->aircraft_file, &c->engines_file);
  app.add_flag("-q,--quiet", quiet, "print nothing but errors (notes stay in truth.json)");
}

}  // namespace


SimCommandLine ParseSimCommandLine(const std::vector<std::string>& args) {
  SimCommandLine result;
  CLI::App app{
      "ste_sim " STE_VERSION
      ": simulate ADS-B climbs of one aircraft type from a known drag polar (C_D = C_D0 + k C_L^2,\n"
      "k = 1/(pi A e)) with a point-mass total-energy model (exact OpenAP/Bartel-Young climb thrust, ISA).\n"
      "Writes DIR/<TYPE>_sim<seed>_<i>.csv, DIR/manifest.csv and DIR/truth.json.\n"
      "Exit codes: 0 ok, 64 bad options, 65 bad --aircraft/--engines row, 66 such a file missing, 71 a resource limit, 73 output not\n"
      "writable (or holding files ste_sim did not write, without --force, or another run writes there), 78 unknown type or unflyable configuration."};
  services::SimRun& c = result.run;
  AddOptions(app, &c);
  AddVersionFlag(app, "ste_sim");
  if (const int rc = ParseOrExitCode(app, args, &result.message); rc >= 0) {
    result.exit_code = rc;
    return result;
  }
  c.e_given = app.count("--e") > 0;
  return result;
}

}  // namespace ste::cli
