#include "ste/services/sim_run.h"
#include "ste/services/exit_codes.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "internal/json_output.h"
#include "internal/text.h"
#include "ste/io/atomic_file.h"
#include "ste/io/errors.h"
#include "ste/io/output_directory.h"
#include "ste/io/trajectory_writer.h"
#include "ste/model/model_options.h"
#include "ste/physics/drag_polar.h"
#include "ste/units.h"

namespace ste::services {
namespace {

using nlohmann::json;
using units::kFoot_m;
using units::kKnot_mps;

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json ScheduleJson(const sim::SpeedSchedule& s) {
  json j;
  j["description"] = s.Describe();
  j["initial_cas_mps"] = s.initial_cas_mps;
  j["initial_cas_kt"] = s.initial_cas_mps / kKnot_mps;
  j["segments"] = json::array();
  for (const auto& seg : s.segments) {
    json g;
    g["kind"] = sim::ToString(seg.kind);
    g["cas_mps"] = seg.cas_mps;
    g["cas_kt"] = seg.cas_mps / kKnot_mps;
    if (seg.kind == sim::SpeedSegmentKind::kHoldCas) {
      g["end_alt_m"] = std::isfinite(seg.end_alt_m) ? json(seg.end_alt_m) : json(nullptr);  // null: to the end
      g["end_alt_ft"] = std::isfinite(seg.end_alt_m) ? json(seg.end_alt_m / kFoot_m) : json(nullptr);
    } else {
      g["climb_share"] = seg.climb_share;
    }
    j["segments"].push_back(g);
  }
  return j;
}

json EffectsJson(const sim::EffectRecord& r) {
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
  j["bank_deg"] = e.bank_rad / units::kDeg_rad;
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
  j["lag_stream"] = sim::ToString(e.lag_stream);
  return j;
}

// truth.json without its flights: the polar, the aircraft, the model, the
// observation model, and a note when the true e lies where a default fit
// cannot recover it.
json TruthJson(std::ostream& err, const SimRun& c, const aircraft::AircraftSpec& ac, bool e_given, double cd0_true, double m_lo,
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
  if (fo.whole_flight)
    truth["whole_flight"] = {{"cruise_alt_ft", fo.whole.cruise_alt_ft}, {"cruise_s", fo.whole.cruise_s},
                             {"descent_cas_kt", fo.whole.descent_cas_kt}, {"end_alt_ft", fo.whole.end_alt_ft},
                             {"idle_thrust_level", fo.whole.idle_thrust_level},
                             {"idle_fraction_of_takeoff", physics::TurbofanThrust::kIdleFraction}};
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
    if (!quiet) err << "ste_sim: note: " << note.str() << "\n";
  }
  return truth;
}

// A flight's entry in truth.json.
json FlightJson(const sim::SimulatedFlight& f, const std::string& name, int i) {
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

int RunSim(const SimRun& run, std::ostream& out, std::ostream& err) {
  SimRun c = run;
  sim::FleetOptions& fo = c.fo;
  sim::SimOptions& so = fo.base;
  const std::string &type = c.type, &engine_s = c.engine_s, &out_dir = c.out_dir, &mass_range_s = c.mass_range_s;
  const double &cd0 = c.cd0, &e = c.e;
  const bool& quiet = c.quiet;
  std::optional<io::OutputDirectory> outputs;  // locked; written through a staging directory
  try {
    fo.typecode = type;
    fo.cd0 = cd0;
    fo.oswald_e = e;
    fo.randomise_schedule = !c.fixed_schedule;
    if (!aircraft::FromString(engine_s, &fo.engine)) {
      err << "ste_sim: --engine '" << engine_s << "' unknown (default, max-thrust)\n";
      return services::kExitUsage;
    }
    if (!mass_range_s.empty()) {
      double lo, hi;
      char extra;
      if (std::sscanf(mass_range_s.c_str(), "%lf,%lf%c", &lo, &hi, &extra) != 2) {
        err << "ste_sim: --mass-range '" << mass_range_s << "' must be MIN,MAX in kg, e.g. 250000,350000\n";
        return services::kExitUsage;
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
        err << "ste_sim: --" << why << "\n";
        return services::kExitUsage;
      }
    }

    const aircraft::AircraftDatabase db = aircraft::AircraftDatabase::Builtin().WithFiles(c.aircraft_file, c.engines_file);
    aircraft::AircraftSpec ac;
    try {
      ac = db.Find(type, fo.engine);
    } catch (const aircraft::UnknownAircraftError&) {
      std::string known;
      for (const auto& t : db.Typecodes()) known += (known.empty() ? "" : ", ") + t;
      err << "ste_sim: unknown aircraft type '" << type << "' (known: " << known << ")\n";
      return services::kExitConfig;
    }
    so.typecode = ac.typecode;
    outputs.emplace(out_dir, "ste_sim", c.force);  // refuses a foreign or busy directory before simulating
    // Validate everything before touching the disk.
    {
      std::string why;
      if (custom_mass && !(fo.mass_min_kg >= 0.5 * ac.oew_kg && fo.mass_max_kg <= 1.2 * ac.mtow_kg)) {
        err << "ste_sim: --mass-range " << mass_range_s << " kg must lie within [0.5 OEW, 1.2 MTOW] = ["
                  << 0.5 * ac.oew_kg << ", " << 1.2 * ac.mtow_kg << "] kg for " << ac.typecode << " (OEW "
                  << ac.oew_kg << " kg, MTOW " << ac.mtow_kg << " kg)\n";
        return services::kExitUsage;
      }
      if (!fo.Validate(&why)) {
        err << "ste_sim: " << why << "\n";
        return services::kExitUsage;
      }
      sim::SimOptions probe = so;
      probe.cd0 = std::isnan(cd0) ? sim::DefaultCd0(ac) : cd0;
      probe.oswald_e = e;
      probe.mass_kg = 1.0;
      if (!probe.Validate(&why)) {
        err << "ste_sim: " << why << "\n";
        return services::kExitUsage;
      }
    }

    const std::string dir = out_dir.empty() || out_dir.back() == '/' ? out_dir : out_dir + "/";
    double m_lo = fo.mass_min_kg, m_hi = fo.mass_max_kg;
    if (std::isnan(m_lo)) sim::DefaultMassRange(ac, &m_lo, &m_hi);
    const double cd0_true = std::isnan(cd0) ? sim::DefaultCd0(ac) : cd0;
    const double e_true = e;
    const double k = physics::InducedDragFactor(e_true, ac.aspect_ratio);

    json truth = TruthJson(err, c, ac, c.e_given, cd0_true, m_lo, m_hi);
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
      } catch (const std::runtime_error& e) {
        err << "ste_sim: flight " << i << ": " << e.what() << "\n";
        return services::kExitConfig;
      }
      const std::string name = ac.typecode + "_sim" + std::to_string(fo.seed) + "_" + std::to_string(i) + ".csv";
      f.observed.file = name;
      manifest << name << "," << ac.typecode << "\n";
      json fj = FlightJson(f, name, i);
      truth["flights"].push_back(fj);
      observed.push_back(std::move(f.observed));
    }
    for (const auto& obs : observed) io::WriteTrajectoryCsv(obs, outputs->Path(dir + obs.file));
    io::WriteFileAtomically(outputs->Path(dir + "manifest.csv"), manifest.str());
    io::WriteFileAtomically(outputs->Path(dir + "truth.json"), internal::VersionedJson(truth, 1));
    outputs->Commit();
    if (!quiet)
      out << "ste_sim: wrote " << fo.n_flights << " " << ac.typecode << " flights (cd0 " << cd0_true << ", e "
              << e_true << ", k " << k << ") to " << out_dir << "\n";
    return services::kExitOk;
  } catch (const io::DataError& e) {
    const std::string shown = outputs ? outputs->Shown(e.what()) : std::string(e.what());
    if (run.failure) *run.failure = RunFailure{e.kind(), e.file(), e.line(), e.column(), shown};
    err << "ste_sim: " << shown << "\n";
    return services::ExitCodeFor(e);
  } catch (const std::invalid_argument& e) {
    err << "ste_sim: " << e.what() << "\n";
    return services::kExitUsage;
  } catch (const std::exception& e) {
    if (const std::string resource = io::ResourceFailure(e); !resource.empty()) {
      err << "ste_sim: " << resource << "\n";
      return services::kExitOsError;
    }
    err << "ste_sim: internal error: " << e.what() << "\n";
    return services::kExitSoftware;
  }
}

}  // namespace ste::services
