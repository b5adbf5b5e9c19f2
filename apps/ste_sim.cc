// ste_sim: simulate ADS-B climbs of one aircraft type from a known drag polar.
//
//   ste_sim --type B744 --flights 10 --seed 7 --out sim/ [--effect wind=25 --effect bank=25 ...]
//
// Writes DIR/<TYPE>_sim<seed>_<i>.csv (the trajectory CSV input format), DIR/manifest.csv
// (file,typecode) and DIR/truth.json (every true value), all atomically. Same seed, same bytes.
// Exit codes: 0 ok, 64 bad options, 65 a bad --aircraft/--engines row, 66 such a file missing,
// 73 output not writable (or holding files ste_sim did not write, without --force), 78 unknown
// type or a configuration the aircraft cannot fly (e.g. too heavy to climb), 70 internal error.
#include <CLI/CLI.hpp>

#include "version_and_parse.h"
#include "cli_checks.h"
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include "aircraft_table_options.h"
#include "ste/aircraft/aircraft_db.h"
#include "ste/build_info.h"
#include "internal/json_output.h"
#include "internal/text.h"
#include "ste/io/atomic_file.h"
#include "ste/io/errors.h"
#include "ste/io/output_directory.h"
#include "ste/io/trajectory_writer.h"
#include "ste/model/model_options.h"
#include "ste/physics/drag_polar.h"
#include "ste/sim/simulator.h"
#include "ste/units.h"

namespace {

using nlohmann::json;
using ste::units::kFoot_m;
using ste::units::kKnot_mps;

json ScheduleJson(const ste::sim::SpeedSchedule& s) {
  json j;
  j["description"] = s.Describe();
  j["initial_cas_mps"] = s.initial_cas_mps;
  j["initial_cas_kt"] = s.initial_cas_mps / kKnot_mps;
  j["segments"] = json::array();
  for (const auto& seg : s.segments) {
    json g;
    g["kind"] = ste::sim::ToString(seg.kind);
    g["cas_mps"] = seg.cas_mps;
    g["cas_kt"] = seg.cas_mps / kKnot_mps;
    if (seg.kind == ste::sim::SpeedSegmentKind::kHoldCas) {
      g["end_alt_m"] = std::isfinite(seg.end_alt_m) ? json(seg.end_alt_m) : json(nullptr);  // null: to the end
      g["end_alt_ft"] = std::isfinite(seg.end_alt_m) ? json(seg.end_alt_m / kFoot_m) : json(nullptr);
    } else {
      g["climb_share"] = seg.climb_share;
    }
    j["segments"].push_back(g);
  }
  return j;
}

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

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

json EffectsJson(const ste::sim::EffectRecord& r) {
  const auto& e = r.effects;
  json j;
  j["active"] = e.ActiveNames();
  j["wind_ref_mps"] = e.wind_ref_mps;
  j["wind_ref_alt_m"] = e.wind_ref_alt_m;
  j["wind_shear_inertia"] = e.wind_shear_inertia;
  j["temperature_dT_K"] = e.temperature_dT_K;
  j["derate"] = e.derate;
  j["thrust"] = e.thrust_level;
  j["bank_rad"] = e.bank_rad;
  j["bank_deg"] = e.bank_rad / ste::units::kDeg_rad;
  j["bank_duration_s"] = e.bank_duration_s;
  j["bank_roll_rate_radps"] = e.bank_roll_rate_radps;
  j["bank_trigger_alt_m"] = Num(r.bank_trigger_alt_m);
  j["bank_start_time_s"] = Num(r.bank_start_s);
  j["bank_end_time_s"] = Num(r.bank_end_s);
  j["config_dcd0"] = e.config_dcd0;
  j["config_k_factor"] = e.config_k_factor;
  j["config_retract_alt_m"] = e.config_retract_alt_m;
  j["config_retract_time_s"] = Num(r.config_retract_time_s);
  j["fuelburn"] = e.fuelburn;
  j["fuel_burnt_kg"] = r.fuel_burnt_kg;
  j["lag_s"] = e.lag_s;
  j["lag_stream"] = ste::sim::ToString(e.lag_stream);
  return j;
}

// The options' parsed values. Defaults are the library's: the option structs'
// default values, bound directly.
struct SimCli {
  ste::sim::FleetOptions fo;
  std::string type, engine_s = ste::aircraft::ToString(ste::sim::FleetOptions().engine), out_dir, mass_range_s,
                    aircraft_file, engines_file;
  double cd0 = ste::sim::FleetOptions::kUseDatabase(), e = ste::sim::OswaldInsideFitPrior();
  bool no_quantise = false, no_noise = false, fixed_schedule = false, force = false;
  bool quiet = false;
  std::vector<std::string> effect_specs;
};

void AddOptions(CLI::App& app, SimCli* c) {
  using namespace ste;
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
      ->check(cli::SeedCheck());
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
      ->check(cli::NonEmptyPath());
  app.add_flag("--force", force, "write into --out even if it holds files ste_sim did not write (they are kept)");
  cli::AddAircraftTableOptions(app, &c->aircraft_file, &c->engines_file);
  app.add_flag("-q,--quiet", quiet, "print nothing but errors (notes stay in truth.json)");
}

// truth.json without its flights: the polar, the aircraft, the model, the
// observation model, and a note when the true e lies where a default fit
// cannot recover it.
json TruthJson(const SimCli& c, const ste::aircraft::AircraftSpec& ac, bool e_given, double cd0_true, double m_lo,
               double m_hi) {
  using namespace ste;
  const sim::FleetOptions& fo = c.fo;
  const sim::SimOptions& so = fo.base;
  const double e_true = c.e;
  const double k = physics::InducedDragFactor(e_true, ac.aspect_ratio);
  const model::ModelOptions fit_defaults;
  const bool quiet = c.quiet, fixed_schedule = c.fixed_schedule;
  const std::vector<std::string>& effect_specs = c.effect_specs;
  json truth;
  truth["generator"] = std::string("ste_sim ") + STE_VERSION;
  truth["typecode"] = ac.typecode;
  truth["engine"] = ac.engine.name;
  truth["engine_choice"] = aircraft::ToString(fo.engine);
  truth["seed"] = fo.seed;
  truth["n_flights"] = fo.n_flights;
  std::ostringstream e_source;
  if (e_given)
    e_source << "--e";
  else
    e_source << "default: the centre of ste_fit's default prior of e, " << fit_defaults.EPriorText() << " (OpenAP's e for "
             << ac.typecode << ": " << sim::DefaultOswald(ac) << ")";
  truth["polar"] = {{"cd0", cd0_true},
                    {"e", e_true},
                    {"e_source", e_source.str()},
                    {"k", k},
                    {"aspect_ratio", ac.aspect_ratio}};
  truth["aircraft"] = {{"wing_area_m2", ac.wing_area_m2}, {"oew_kg", ac.oew_kg}, {"mtow_kg", ac.mtow_kg},
                       {"n_engines", ac.n_engines}};
  truth["model"] = {{"thrust_form", "exact"},
                    {"atmosphere", "isa"},
                    {"integration_dt_s", so.integration_dt_s},
                    {"vertical_rate", "pressure-altitude rate (barometric)"},
                    {"mass_kg", "true mass interpolated at each observation time (row order)"}};
  truth["mass_range_kg"] = {m_lo, m_hi};
  truth["randomised_schedule"] = !fixed_schedule;
  truth["effect_specs"] = effect_specs;
  const auto& ob = so.obs;
  truth["observation"] = {{"obs_interval_s", so.obs_interval_s},  {"interval_jitter_s", ob.interval_jitter_s},
                          {"gap_probability", ob.gap_probability}, {"gap_min_s", ob.gap_min_s},
                          {"gap_max_s", ob.gap_max_s},            {"quantise", ob.quantise},
                          {"sigma_altitude_ft", ob.sigma_altitude_ft},
                          {"sigma_groundspeed_kt", ob.sigma_groundspeed_kt},
                          {"sigma_vertical_rate_fpm", ob.sigma_vertical_rate_fpm},
                          {"sigma_track_deg", ob.sigma_track_deg},  {"sigma_position_m", ob.sigma_position_m},
                          {"sigma_tas_kt", ob.sigma_tas_kt},       {"sigma_temperature_K", ob.sigma_temperature_K},
                          {"tas", ob.tas},                         {"temperature", ob.temperature},
                          {"roll", ob.roll}};
  // A truth outside ste_fit's default prior of e cannot be recovered by a
  // default fit: its posterior piles against the bound, and along the
  // C_D0-k-mass ridge C_D0 and the masses move to make up for it.
  truth["notes"] = json::array();
  const bool e_outside = e_true < fit_defaults.e_min || e_true > fit_defaults.e_max;
  const bool e_far = !fit_defaults.e_prior_flat() &&
                     std::fabs(e_true - fit_defaults.e_prior_mean) > 2.0 * fit_defaults.e_prior_sd;
  if (e_outside || e_far) {
    std::ostringstream note;
    note << "true e " << e_true << (e_outside ? " lies outside" : " lies more than 2 sd from the mean of")
         << " ste_fit's default prior of e, " << fit_defaults.EPriorText()
         << (e_outside ? ": a default fit cannot recover it (widen the prior with --e-min/--e-max)"
                       : ": a climb does not identify e, so a default fit pulls it towards the prior (--e-prior)");
    truth["notes"].push_back(note.str());
    if (!quiet) std::cerr << "ste_sim: note: " << note.str() << "\n";
  }
  return truth;
}

// A flight's entry in truth.json.
json FlightJson(const ste::sim::SimulatedFlight& f, const std::string& name, int i) {
  using namespace ste;
  json fj;
  fj["file"] = internal::ToValidUtf8(name);
  fj["index"] = i;
  fj["seed"] = f.options.seed;
  fj["icao24"] = internal::ToValidUtf8(f.options.icao24);
  fj["callsign"] = internal::ToValidUtf8(f.options.callsign);
  fj["n_rows"] = f.observed.size();
  fj["start_time_s"] = f.truth.time_s.front();
  fj["end_time_s"] = f.truth.time_s.back();
  fj["mass_start_kg"] = f.truth.mass_kg.front();
  fj["mass_end_kg"] = f.truth.mass_kg.back();
  fj["mass_kg"] = f.mass_at_obs_kg;
  fj["thrust_factor"] = f.options.thrust_factor;
  fj["thrust_factor_effective"] = f.effects.thrust_factor_effective;
  fj["dT_K"] = f.options.dT_K;
  fj["cd_noise_sd"] = f.options.cd_noise_sd;
  fj["cd_noise_interval_s"] = f.options.cd_noise_interval_s;
  fj["total_dT_K"] = f.effects.total_dT_K;
  fj["start_heading_deg"] = f.options.start_heading_deg;
  fj["start_alt_ft"] = f.options.start_alt_ft;
  fj["end_alt_ft"] = f.options.end_alt_ft;
  fj["schedule"] = ScheduleJson(f.schedule);
  fj["effects"] = EffectsJson(f.effects);
  return fj;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ste;
  CLI::App app{
      "ste_sim " STE_VERSION
      ": simulate ADS-B climbs of one aircraft type from a known drag polar (C_D = C_D0 + k C_L^2,\n"
      "k = 1/(pi A e)) with a point-mass total-energy model (exact OpenAP/Bartel-Young climb thrust, ISA).\n"
      "Writes DIR/<TYPE>_sim<seed>_<i>.csv, DIR/manifest.csv and DIR/truth.json.\n"
      "Exit codes: 0 ok, 64 bad options, 65 bad --aircraft/--engines row, 66 such a file missing, 71 a resource limit, 73 output not\n"
      "writable (or holding files ste_sim did not write, without --force, or another run writes there), 78 unknown type or unflyable configuration."};
  SimCli c;
  AddOptions(app, &c);
  sim::FleetOptions& fo = c.fo;
  sim::SimOptions& so = fo.base;
  const std::string &type = c.type, &engine_s = c.engine_s, &out_dir = c.out_dir, &mass_range_s = c.mass_range_s;
  const double &cd0 = c.cd0, &e = c.e;  // references: bound before parsing
  const bool& quiet = c.quiet;
  cli::AddVersionFlag(app, "ste_sim");
  if (const int rc = cli::ParseOrExitCode(app, argc, argv); rc >= 0) return rc;

  std::optional<io::OutputDirectory> out;  // locked; written through a staging directory
  try {
    fo.typecode = type;
    fo.cd0 = cd0;
    fo.oswald_e = e;
    fo.randomise_schedule = !c.fixed_schedule;
    if (!aircraft::FromString(engine_s, &fo.engine)) {
      std::cerr << "ste_sim: --engine '" << engine_s << "' unknown (default, max-thrust)\n";
      return io::kExitUsage;
    }
    if (!mass_range_s.empty()) {
      double lo, hi;
      char extra;
      if (std::sscanf(mass_range_s.c_str(), "%lf,%lf%c", &lo, &hi, &extra) != 2) {
        std::cerr << "ste_sim: --mass-range '" << mass_range_s << "' must be MIN,MAX in kg, e.g. 250000,350000\n";
        return io::kExitUsage;
      }
      fo.mass_min_kg = lo;
      fo.mass_max_kg = hi;
    }
    const bool custom_mass = !mass_range_s.empty();
    so.typecode = type;
    so.obs.quantise = !c.no_quantise;
    if (c.no_noise) {
      so.obs.sigma_altitude_ft = so.obs.sigma_groundspeed_kt = so.obs.sigma_vertical_rate_fpm = 0;
      so.obs.sigma_track_deg = so.obs.sigma_position_m = so.obs.sigma_tas_kt = so.obs.sigma_temperature_K = 0;
    }
    for (const auto& spec : c.effect_specs) {
      std::string why;
      if (!sim::ParseEffect(spec, &so.effects, &why)) {
        std::cerr << "ste_sim: --" << why << "\n";
        return io::kExitUsage;
      }
    }

    const aircraft::AircraftDatabase db = aircraft::AircraftDatabase::Builtin().WithFiles(c.aircraft_file, c.engines_file);
    aircraft::AircraftSpec ac;
    try {
      ac = db.Find(type, fo.engine);
    } catch (const aircraft::UnknownAircraftError& err) {
      std::string known;
      for (const auto& t : db.Typecodes()) known += (known.empty() ? "" : ", ") + t;
      std::cerr << "ste_sim: unknown aircraft type '" << type << "' (known: " << known << ")\n";
      return io::kExitConfig;
    }
    so.typecode = ac.typecode;
    out.emplace(out_dir, "ste_sim", c.force);  // refuses a foreign or busy directory before simulating
    // Validate everything before touching the disk.
    {
      std::string why;
      if (custom_mass && !(fo.mass_min_kg >= 0.5 * ac.oew_kg && fo.mass_max_kg <= 1.2 * ac.mtow_kg)) {
        std::cerr << "ste_sim: --mass-range " << mass_range_s << " kg must lie within [0.5 OEW, 1.2 MTOW] = ["
                  << 0.5 * ac.oew_kg << ", " << 1.2 * ac.mtow_kg << "] kg for " << ac.typecode << " (OEW "
                  << ac.oew_kg << " kg, MTOW " << ac.mtow_kg << " kg)\n";
        return io::kExitUsage;
      }
      if (!fo.Validate(&why)) {
        std::cerr << "ste_sim: " << why << "\n";
        return io::kExitUsage;
      }
      sim::SimOptions probe = so;
      probe.cd0 = std::isnan(cd0) ? sim::DefaultCd0(ac) : cd0;
      probe.oswald_e = e;
      probe.mass_kg = 1.0;
      if (!probe.Validate(&why)) {
        std::cerr << "ste_sim: " << why << "\n";
        return io::kExitUsage;
      }
    }

    const std::string dir = out_dir.empty() || out_dir.back() == '/' ? out_dir : out_dir + "/";
    double m_lo = fo.mass_min_kg, m_hi = fo.mass_max_kg;
    if (std::isnan(m_lo)) sim::DefaultMassRange(ac, &m_lo, &m_hi);
    const double cd0_true = std::isnan(cd0) ? sim::DefaultCd0(ac) : cd0;
    const double e_true = e;
    const double k = physics::InducedDragFactor(e_true, ac.aspect_ratio);

    json truth = TruthJson(c, ac, app.count("--e") > 0, cd0_true, m_lo, m_hi);
    truth["flights"] = json::array();
    std::ostringstream manifest;
    manifest << "file,typecode\n";
    // Simulate everything first (keeping only the observations and the truth summary), so that
    // a flight the aircraft cannot fly leaves no partial output behind.
    std::vector<trajectory::RawTrajectory> observed;
    observed.reserve(static_cast<size_t>(fo.n_flights));
    for (int i = 0; i < fo.n_flights; ++i) {
      sim::SimulatedFlight f;
      try {
        f = sim::SimulateFleetFlight(ac, fo, i);
      } catch (const std::runtime_error& err) {
        std::cerr << "ste_sim: flight " << i << ": " << err.what() << "\n";
        return io::kExitConfig;
      }
      const std::string name = ac.typecode + "_sim" + std::to_string(fo.seed) + "_" + std::to_string(i) + ".csv";
      f.observed.file = name;
      manifest << name << "," << ac.typecode << "\n";
      json fj = FlightJson(f, name, i);
      truth["flights"].push_back(fj);
      observed.push_back(std::move(f.observed));
    }
    for (const auto& obs : observed) io::WriteTrajectoryCsv(obs, out->Path(dir + obs.file));
    io::WriteFileAtomically(out->Path(dir + "manifest.csv"), manifest.str());
    io::WriteFileAtomically(out->Path(dir + "truth.json"), internal::VersionedJson(truth, 1));
    out->Commit();
    if (!quiet)
      std::cout << "ste_sim: wrote " << fo.n_flights << " " << ac.typecode << " flights (cd0 " << cd0_true << ", e "
              << e_true << ", k " << k << ") to " << out_dir << "\n";
    return io::kExitOk;
  } catch (const io::DataError& err) {
    std::cerr << "ste_sim: " << (out ? out->Shown(err.what()) : std::string(err.what())) << "\n";
    return err.exit_code();
  } catch (const std::invalid_argument& err) {
    std::cerr << "ste_sim: " << err.what() << "\n";
    return io::kExitUsage;
  } catch (const std::exception& err) {
    if (const std::string resource = io::ResourceFailure(err); !resource.empty()) {
      std::cerr << "ste_sim: " << resource << "\n";
      return io::kExitOsError;
    }
    std::cerr << "ste_sim: internal error: " << err.what() << "\n";
    return io::kExitSoftware;
  }
}
