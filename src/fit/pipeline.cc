#include "ste/fit/pipeline.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <thread>

#include "ste/aircraft/published_polars.h"
#include "ste/fit/polar_comparison.h"
#include "ste/fit/posterior.h"
#include "internal/text.h"
#include "ste/io/manifest.h"
#include "ste/io/trajectory_csv.h"
#include "internal/threads.h"

namespace ste::fit {
namespace {

using internal::Upper;

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

using internal::Fixed;

}  // namespace

namespace {

// The later of two usable flights of a type that are the same climb is skipped,
// with the reason naming the one kept.
void SkipDuplicateClimbs(LoadResult* out) {
  auto& fl = out->flights;
  for (size_t j = 0; j < fl.size(); ++j) {
    if (!fl[j].usable) continue;
    for (size_t i = 0; i < j; ++i) {
      if (!fl[i].usable || fl[i].typecode != fl[j].typecode || !DuplicateClimb(fl[i].series, fl[j].series)) continue;
      fl[j].usable = false;
      fl[j].error_kind = io::ErrorKind::kNone;  // nothing wrong with the file; it is counted once
      const std::string why = SameClimbContent(fl[i].series, fl[j].series)
                                  ? "identical timestamps and altitudes"
                                  : "icao24 " + fl[j].series.icao24 + ", overlapping windows";
      fl[j].error = fl[j].file + ": the same climb as " + fl[i].file + " (" + why +
                    "): counted once (--keep-duplicates keeps both)";
      break;
    }
  }
}

// The engines each fuel-flow value stands for (PreprocessOptions::fuel_flow_engines).
double FuelFlowEngines(FitRequest::FuelFlowConvention c, const aircraft::AircraftSpec& ac) {
  switch (c) {
    case FitRequest::FuelFlowConvention::kTotal: return 1.0;
    case FitRequest::FuelFlowConvention::kPerEngine: return ac.n_engines;
    case FitRequest::FuelFlowConvention::kUnstated:
    case FitRequest::FuelFlowConvention::kIgnore: return 0.0;
  }
  return 0.0;
}

bool HasFuelFlow(const trajectory::RawTrajectory& raw) {
  for (double v : raw.fuel_flow_kg_s)
    if (std::isfinite(v)) return true;
  return false;
}

// The phases ste_fit has a thrust model for (--phases, FitRequest::phases).
bool IsFittedPhase(trajectory::FlightPhase p) {
  using trajectory::FlightPhase;
  return p == FlightPhase::kClimb || p == FlightPhase::kClimbHigh || p == FlightPhase::kDescent ||
         p == FlightPhase::kDescentLow;
}

// The fitted phases the file holds a qualifying segment of, each once, in time order.
std::vector<trajectory::FlightPhase> PhasesIn(const std::vector<trajectory::PhaseSegment>& segments,
                                              const FitRequest& req) {
  std::vector<trajectory::FlightPhase> out;
  for (const trajectory::PhaseSegment& seg : segments)
    if (IsFittedPhase(seg.phase) && req.SegmentQualifies(seg) && std::find(out.begin(), out.end(), seg.phase) == out.end())
      out.push_back(seg.phase);
  return out;
}

// The requested phases of one whole-flight file, one input per segment, tied
// by flight_key. A phase the file lacks, or a segment that cannot be
// preprocessed, is a warning on the file's first series; the file fails only
// when no segment is left. @throw io::DataError then.
std::vector<FlightInput> PreprocessPhases(const trajectory::RawTrajectory& raw,
                                          const std::vector<trajectory::PhaseSegment>& segments,
                                          trajectory::PreprocessOptions pre, const FitRequest& req,
                                          const FlightInput& file, const std::vector<std::string>& type_notes) {
  std::vector<FlightInput> out;
  std::vector<std::string> notes = type_notes, failures;
  auto add = [&](trajectory::FlightPhase phase, const trajectory::PreprocessOptions& opts) {
    FlightInput f = file;
    f.phase = phase;
    try {
      f.series = trajectory::Preprocess(raw, opts);
    } catch (const io::DataError& e) {
      std::string why = e.what();  // without the file name, which the note's file carries
      const std::string prefix = raw.file + ": ";
      if (why.rfind(prefix, 0) == 0) why.erase(0, prefix.size());
      failures.push_back("the " + std::string(trajectory::ToString(phase)) + " of " +
                         io::FormatTimestamp(opts.segment_start_s) + " could not be used (" + why + ")");
      return;
    }
    f.series.typecode = f.typecode;
    f.series.phase = phase;
    f.series.flight_key = file.file;
    f.usable = true;
    out.push_back(std::move(f));
  };
  // Every phase, the climb too, is taken from the segmentation: a level-off
  // within 3,000-10,000 ft is flown at reduced thrust, not at maximum climb,
  // so it ends one climb segment and the next climb starts a new one.
  for (trajectory::FlightPhase phase : req.phases) {
    int found = 0, short_ones = 0;
    for (const trajectory::PhaseSegment& seg : segments) {
      if (seg.phase != phase) continue;
      if (!req.SegmentQualifies(seg)) {
        ++short_ones;
        continue;
      }
      trajectory::PreprocessOptions o = pre;
      o.segment_start_s = seg.start_s;
      o.segment_end_s = seg.end_s;
      o.segment_name = trajectory::ToString(phase);
      add(phase, o);
      ++found;
    }
    if (found == 0)
      failures.push_back(std::string("no ") + trajectory::ToString(phase) + " of at least " +
                         std::to_string(static_cast<int>(req.min_segment_s)) + " s or " +
                         std::to_string(static_cast<int>(std::lround(req.min_segment_span_m / units::kFoot_m))) +
                         " ft in the file" +
                         (short_ones > 0 ? " (" + std::to_string(short_ones) + " shorter)" : std::string()));
  }
  if (out.empty()) {
    std::string msg = "none of the requested phases could be used";
    for (const std::string& n : failures) msg += "; " + n;
    throw io::DataError(file.file, 0, 0, msg);
  }
  for (const std::string& why : failures) notes.push_back(why + ": the flight is fitted without it");
  std::vector<std::string>& w = out.front().series.warnings;
  w.insert(w.begin(), notes.begin(), notes.end());
  return out;
}

}  // namespace

LoadResult LoadFlights(const FitRequest& req) {
  LoadResult out;
  // Every input, a file or a text in memory, as its name, its reader and a manifest's typecode.
  struct Source {
    std::string name, manifest_typecode;
    std::function<trajectory::RawTrajectory()> read;
  };
  std::vector<Source> sources;
  for (const io::InputFile& in : io::ListInputs(req.inputs, &out.notes, req.allow_outside_manifest))
    sources.push_back({io::InputName(in.path), in.typecode, [&req, path = in.path] { return io::ReadTrajectoryCsv(path, req.csv); }});
  for (const TextInput& t : req.texts)
    sources.push_back({t.name, t.typecode, [&req, &t] { return io::ReadTrajectoryCsvFromString(t.text, t.name, req.csv); }});
  for (const Source& in : sources) {
    FlightInput f;
    f.file = in.name;
    try {
      const auto t_read = Clock::now();
      trajectory::RawTrajectory raw = in.read();
      out.read_seconds += Seconds(t_read);
      f.rows_read = static_cast<int>(raw.time_s.size());
      // Type: --type forces; else the file's typecode column; else the manifest's.
      f.typecode = Upper(!req.type_override.empty() ? req.type_override
                                                    : (!raw.typecode.empty() ? raw.typecode : in.manifest_typecode));
      if (f.typecode.empty())
        throw io::DataError(f.file, 0, 0, "no typecode column and no --type given", io::ErrorKind::kUsage);
      std::vector<std::string> type_notes;
      if (!req.type_override.empty() && !raw.typecode.empty() && Upper(raw.typecode) != f.typecode)
        type_notes.push_back("--type " + f.typecode + " overrides the file's typecode " + raw.typecode +
                             ": fitted as " + f.typecode);
      trajectory::PreprocessOptions pre = req.preprocess;
      try {  // an unknown type is reported when the type is fitted; here it only skips the lift check
        const aircraft::AircraftSpec ac = ResolveAircraft(f.typecode, req);
        pre.lift_check_wing_area_m2 = ac.wing_area_m2;
        pre.lift_check_min_mass_kg = ac.mass_prior().lower_kg;
        pre.clean_check_max_mass_kg = ac.mass_prior().upper_kg;
        pre.fuel_flow_engines = FuelFlowEngines(req.fuel_flow, ac);
      } catch (const std::exception&) {
      }
      if (req.fuel_flow == FitRequest::FuelFlowConvention::kUnstated && HasFuelFlow(raw))
        type_notes.push_back(
            "the fuelflow column is not used: say whether it is per engine or the total "
            "(--fuel-flow per-engine or --fuel-flow total; --fuel-flow ignore silences this)");
      const auto t_pre = Clock::now();
      // Segmented once: a whole-flight fit cuts the file by it; a climb-only fit only reports what
      // else the file holds, so there a file the segmentation cannot read lists nothing.
      std::vector<trajectory::PhaseSegment> phase_segments;
      try {
        phase_segments = trajectory::SegmentPhases(raw, req.phase_options);
      } catch (const std::exception&) {
        if (req.whole_flight()) throw;
      }
      f.phases_in_file = PhasesIn(phase_segments, req);
      if (req.whole_flight()) {
        std::vector<FlightInput> segments = PreprocessPhases(raw, phase_segments, pre, req, f, type_notes);
        out.preprocess_seconds += Seconds(t_pre);
        for (FlightInput& s : segments) out.flights.push_back(std::move(s));
        continue;
      }
      f.series = trajectory::Preprocess(raw, pre);
      f.series.warnings.insert(f.series.warnings.begin(), type_notes.begin(), type_notes.end());
      out.preprocess_seconds += Seconds(t_pre);
      f.series.typecode = f.typecode;
      f.usable = true;
    } catch (const io::DataError& e) {
      f.error = e.what();
      f.error_kind = e.kind();
      f.error_line = e.line();
      f.error_column = e.column();
    } catch (const std::exception& e) {
      f.error = f.file + ": " + e.what();
      f.error_kind = io::ErrorKind::kData;
    }
    out.flights.push_back(std::move(f));
  }
  if (!req.keep_duplicates) SkipDuplicateClimbs(&out);
  return out;
}

bool SameClimbContent(const trajectory::FlightSeries& a, const trajectory::FlightSeries& b) {
  // Only series with their observed altitudes can be compared by content.
  if (a.size() == 0 || a.size() != b.size() || a.altitude_obs_m.size() != a.size() ||
      b.altitude_obs_m.size() != b.size() || a.t0_epoch_s != b.t0_epoch_s || a.dt_s != b.dt_s)
    return false;
  const auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  for (size_t i = 0; i < a.size(); ++i)
    if (!same(a.altitude_obs_m[i], b.altitude_obs_m[i])) return false;
  return true;
}

bool DuplicateClimb(const trajectory::FlightSeries& a, const trajectory::FlightSeries& b) {
  if (SameClimbContent(a, b)) return true;
  if (a.icao24.empty() || a.size() < 2 || b.size() < 2 || Upper(a.icao24) != Upper(b.icao24)) return false;
  const double a0 = a.t0_epoch_s, a1 = a0 + a.time_s.back();
  const double b0 = b.t0_epoch_s, b1 = b0 + b.time_s.back();
  const double overlap = std::min(a1, b1) - std::max(a0, b0);
  return overlap > 0.5 * std::min(a1 - a0, b1 - b0);
}

std::vector<TypeGroup> GroupByType(const LoadResult& loaded) {
  std::map<std::string, TypeGroup> groups;
  for (size_t i = 0; i < loaded.flights.size(); ++i) {
    const FlightInput& f = loaded.flights[i];
    if (!f.usable) continue;
    TypeGroup& g = groups[f.typecode];
    g.typecode = f.typecode;
    g.flight_indices.push_back(static_cast<int>(i));
  }
  std::vector<TypeGroup> out;
  for (auto& kv : groups) out.push_back(std::move(kv.second));
  return out;
}

std::vector<std::string> FlightNames(const std::vector<std::string>& files, const std::vector<std::string>& suffixes) {
  std::vector<std::string> stems;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string& file = files[i];
    const size_t slash = file.find_last_of('/');
    std::string stem = slash == std::string::npos ? file : file.substr(slash + 1);
    for (const char* ending : {".csv.gz", ".csv", ".gz"}) {
      const std::string e = ending;
      const std::string lower = internal::Lower(stem);
      if (lower.size() > e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0) {
        stem.resize(stem.size() - e.size());
        break;
      }
    }
    if (i < suffixes.size()) stem += suffixes[i];
    stems.push_back(internal::ToValidUtf8(stem));  // names go into CSV, JSON and text outputs
  }
  std::map<std::string, int> count;
  for (const auto& s : stems) ++count[s];
  std::vector<std::string> names;
  for (size_t i = 0; i < stems.size(); ++i)
    names.push_back(count[stems[i]] > 1 ? stems[i] + "#" + std::to_string(i + 1) : stems[i]);
  return names;
}

std::vector<std::string> FlightNames(const TypeFit& fit) {
  // A whole flight's series are named by file and phase ("<file>:descent"), so
  // the stem repeats only where a flight has several segments of one phase.
  std::vector<std::string> files, suffixes;
  for (const auto& f : fit.model.flights) {
    files.push_back(f.file);
    suffixes.push_back(f.flight_key.empty() ? "" : std::string(":") + trajectory::ToString(f.phase));
  }
  return FlightNames(files, suffixes);
}

aircraft::AircraftSpec ResolveAircraft(const std::string& typecode, const FitRequest& req) {
  const auto& db = req.database();
  return req.engine_name.empty() ? db.Find(typecode, req.engine_choice) : db.FindWithEngine(typecode, req.engine_name);
}

bool ParseFuelFlowConvention(const std::string& text, FitRequest::FuelFlowConvention* convention) {
  using C = FitRequest::FuelFlowConvention;
  if (text == "total") *convention = C::kTotal;
  else if (text == "per-engine") *convention = C::kPerEngine;
  else if (text == "ignore") *convention = C::kIgnore;
  else return false;
  return true;
}

bool ParsePhases(const std::string& text, std::vector<trajectory::FlightPhase>* phases, std::string* why) {
  using trajectory::FlightPhase;
  std::vector<FlightPhase> out;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t comma = std::min(text.find(',', begin), text.size());
    const std::string name = text.substr(begin, comma - begin);
    begin = comma + 1;
    FlightPhase p = FlightPhase::kClimb;
    const bool known = trajectory::FromString(name, &p);
    if (!known || !IsFittedPhase(p)) {
      *why = "'" + name + "' is not a phase with a thrust model (climb, climb-high, descent, descent-low)";
      // A cruise flies at T = D with an unknown thrust setting: it measures the drag only through fuel
      // flow and a thrust-specific fuel consumption, which is what it would then identify.
      if (known && p == FlightPhase::kCruise)
        *why += "; a cruise's thrust is its drag at an unknown setting, so it is not fitted (docs/model.md#whole-flights)";
      return false;
    }
    if (std::find(out.begin(), out.end(), p) != out.end()) {
      *why = "'" + name + "' is named twice";
      return false;
    }
    out.push_back(p);
  }
  *phases = std::move(out);
  return true;
}

const char* ToString(FitRequest::ThrustSource source) {
  switch (source) {
    case FitRequest::ThrustSource::kCalibration: return "calibration";
    case FitRequest::ThrustSource::kNone: return "none";
    case FitRequest::ThrustSource::kPrior: return "prior";
  }
  return "calibration";
}

ThrustLevelChoice ChooseThrustLevel(const aircraft::AircraftSpec& ac, const FitRequest& req) {
  ThrustLevelChoice c;
  c.source = req.thrust_source;
  auto level_text = [](const model::ThrustLevel& f) {
    return f.sampled() ? "f ~ LogNormal(log " + Fixed(f.mean, 3) + ", " + Fixed(f.log_sd, 3) + ")"
                       : "f = " + Fixed(f.mean, 3) + " (held)";
  };
  switch (req.thrust_source) {
    case FitRequest::ThrustSource::kNone:
      c.note = "thrust level: uncalibrated maximum-climb thrust, f = 1 (--thrust-calibration none)";
      return c;
    case FitRequest::ThrustSource::kPrior:
      c.level = req.thrust_factor_prior;
      c.note = "thrust level " + level_text(c.level) + " as given (--thrust-factor-prior)";
      return c;
    case FitRequest::ThrustSource::kCalibration: break;
  }
  const aircraft::ThrustCalibrationTable& table = req.calibration();
  const aircraft::ThrustCalibration* r = table.Find(ac.engine.name);
  if (!r)
    throw std::invalid_argument("thrust calibration " + table.name() + " has no row for engine " + ac.engine.name +
                                " and no default row (engine *)");
  c.table = table.name();
  c.record = *r;
  c.engine_matched = !r->is_default();
  c.level = r->Level();
  if (!req.sample_calibrated_level) c.level.log_sd = 0.0;
  c.note = "thrust level " + level_text(c.level) + " from " + table.name() + " line " + std::to_string(r->line) +
           (c.engine_matched ? " (engine " + r->engine + ", " + std::to_string(r->flights) + " flight(s) of known mass)"
                             : " (default row: no calibration for engine " + ac.engine.name +
                                   "; transferred from the calibrated engines, sd of log f " +
                                   Fixed(r->log_sd, 3) + ")");
  return c;
}

TypeFit FitType(const LoadResult& loaded, const TypeGroup& group, const FitRequest& req) {
  TypeFit tf;
  tf.typecode = group.typecode;
  tf.aircraft = ResolveAircraft(group.typecode, req);
  tf.flight_indices = group.flight_indices;
  tf.thrust = ChooseThrustLevel(tf.aircraft, req);
  model::ModelOptions mo = req.model;
  mo.thrust_level = tf.thrust.level;
  std::vector<trajectory::FlightSeries> series;
  for (int i : group.flight_indices) series.push_back(loaded.flights[i].series);
  tf.model = model::BuildSteModel(tf.aircraft, std::move(series), mo);
  tf.map = FitMap(tf.model, req.map);
  tf.descent_check = CheckDescents(&tf.model, &tf.map, req.map);
  // Assumptions common to the fit, in addition to each flight's own.
  const aircraft::MassPrior mp = tf.aircraft.mass_prior();
  tf.assumptions.push_back("engine " + tf.aircraft.engine.name + " (" +
                           (req.engine_name.empty() ? ToString(req.engine_choice) : "named") + " choice), " +
                           std::to_string(tf.aircraft.n_engines) + " engines, maximum climb thrust (Bartel & Young, " +
                           physics::ToString(req.model.thrust_form) + " form) times the thrust level f, no derate");
  tf.assumptions.push_back(tf.thrust.note);
  tf.assumptions.push_back("mass prior Normal(" + Fixed(mp.mean_kg, 0) + ", " + Fixed(mp.sd_kg, 0) +
                           ") kg truncated to [OEW " + Fixed(mp.lower_kg, 0) + ", MTOW " + Fixed(mp.upper_kg, 0) + "]");
  tf.assumptions.push_back("Delta C_D noise sigma_cd = " + Fixed(tf.map.sigma_cd, 4) +
                           (req.model.estimate_sigma_cd ? " (profiled)" : " (fixed)"));
  bool any_tau = false;
  for (const auto& f : tf.model.flights) any_tau |= !f.temperature_obs_K.empty();
  if (!any_tau)
    tf.assumptions.push_back("no temperature data: ISA temperature with deviation " + Fixed(req.model.dT_K, 1) + " K");
  if (req.model.kind == model::ModelKind::kKinematic && req.model.fuel_burn)
    tf.assumptions.push_back("fuel burn from the engine's ICAO climb-out fuel flow scaled by available thrust");
  if (tf.model.has_idle_descent())
    tf.assumptions.push_back("descents at idle thrust: f_idle x " + Fixed(100 * physics::TurbofanThrust::kIdleFraction, 0) +
                             " % of the take-off formula, log f_idle ~ Normal(" + Fixed(std::log(mo.idle_thrust.mean), 2) +
                             ", " + Fixed(mo.idle_thrust.log_sd, 2) + ")");
  if (req.whole_flight()) {
    tf.assumptions.push_back("whole flights: the series of one flight share its mass, less the fuel burned between "
                             "them (+-" + Fixed(100 * mo.segment_burn.rel_sd, 0) + " %)");
    tf.phase_sets = FitPhaseSets(tf, req);
  }
  return tf;
}

std::vector<TypeOutcome> FitTypes(const LoadResult& loaded, const std::vector<TypeGroup>& groups,
                                  const FitRequest& req, int jobs,
                                  const std::function<void(int, int, const std::string&)>& progress) {
  std::vector<TypeOutcome> out(groups.size());
  const int n = static_cast<int>(groups.size());
  if (jobs <= 0) jobs = std::max(1u, std::thread::hardware_concurrency());
  jobs = std::min(jobs, std::max(n, 1));
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      TypeOutcome& o = out[i];
      try {
        o.fit = FitType(loaded, groups[i], req);
        o.ok = true;
      } catch (const aircraft::UnknownAircraftError& e) {
        o.error = e.what();
        o.error_kind = io::ErrorKind::kConfig;
      } catch (const std::invalid_argument& e) {
        o.error = e.what();
        o.error_kind = io::ErrorKind::kConfig;
      } catch (const std::exception& e) {
        const std::string resource = io::ResourceFailure(e);
        o.error = resource.empty() ? std::string("internal error: ") + e.what() : resource;
        o.error_kind = resource.empty() ? io::ErrorKind::kInternal : io::ErrorKind::kResource;
      }
      const int d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, n, groups[i].typecode);
      }
    }
  };
  internal::RunOnThreads(jobs, worker);
  return out;
}

namespace {

bool HasDraws(const Posterior* p) { return p && p->draws_per_chain >= 4 && std::isfinite(p->e.sd); }

}  // namespace

Identifiability AssessIdentifiability(const TypeFit& fit, const Posterior* posterior) {
  Identifiability id;
  const auto& o = fit.model.options;
  const double e_prior_sd = o.EPriorSd();
  if (HasDraws(posterior)) {
    id.source = "posterior";
    id.cd0_contraction = 1.0 - std::pow(posterior->cd0.sd / o.cd0_prior_sd, 2);
    id.e_contraction = 1.0 - std::pow(posterior->e.sd / e_prior_sd, 2);
  } else if (fit.map.laplace.ok) {
    id.source = "laplace";
    id.cd0_contraction = 1.0 - std::pow(fit.map.laplace.cd0_sd / o.cd0_prior_sd, 2);
    id.e_contraction = 1.0 - std::pow(fit.map.laplace.e_sd / e_prior_sd, 2);
  }
  // One verdict per run: the posterior's own bound check, when it fires, is
  // what the output's warning says too, so the verdict says the same.
  std::string v;
  if (HasDraws(posterior) && posterior->e_piled_at_bound())
    v = "e piles against a bound of its prior: not identified by these data";
  else if (!std::isfinite(id.e_contraction) || id.e_contraction < 0.5)
    v = "e is weakly identified (prior-dominated): report k and e with their prior in mind";
  else if (o.kind == model::ModelKind::kKinematic && o.state_prior_normaliser)
    // What constrains e is the trajectory prior's normaliser (docs/model.md),
    // whose approximation has been checked (SBC) only where e stays near its prior.
    v = "e is constrained by the data beyond its prior, through the trajectory prior's normaliser, whose "
        "approximation is not verified where e moves far from its prior (docs/model.md): treat e and k as "
        "unverified";
  else
    v = "e is constrained by the data beyond its prior";
  if (!HasDraws(posterior) && fit.map.e_on_prior_bound) v = "e sits on a prior bound: not identified by these data";
  id.verdict = v;
  return id;
}

namespace {

// A fitted polar below the lowest published clean C_D0 is implausible for an airliner.
constexpr double kLowestPublishedCleanCd0 = aircraft::kPublishedCleanCd0Low;

// C_D0 (posterior mean, else MAP) below kLowestPublishedCleanCd0 with a thrust
// level that no flight of this engine calibrated: the likely cause, named.
std::string LowCd0ThrustWarning(const TypeFit& fit, const Posterior* posterior) {
  const double cd0 = HasDraws(posterior) ? posterior->cd0.mean : fit.map.cd0;
  const bool uncalibrated = fit.thrust.source == FitRequest::ThrustSource::kNone ||
                            (fit.thrust.source == FitRequest::ThrustSource::kCalibration && !fit.thrust.engine_matched);
  if (!(cd0 < kLowestPublishedCleanCd0) || !uncalibrated) return "";
  // The evidence to quote: the built-in row with the most flights of known mass.
  const aircraft::ThrustCalibration* best = nullptr;
  for (const auto& r : aircraft::ThrustCalibrationTable::Builtin().records())
    if (r.flights > 0 && (!best || r.flights > best->flights)) best = &r;
  const std::string where = fit.thrust.source == FitRequest::ThrustSource::kNone ? std::string("--thrust-calibration none")
                                                        : "engine " + fit.aircraft.engine.name + ", which has no calibration";
  char buf[640];
  if (best)
    std::snprintf(buf, sizeof buf,
                  "C_D0 %.4f lies below the lowest published clean C_D0 (%.3f) with the thrust level f = %.3f of %s: "
                  "the maximum-climb thrust model is too low for real climbs (f = %.3f for the calibrated %s), and a "
                  "thrust level too low reads as too little drag; try --thrust-factor-prior %.3f,0 or calibrate the "
                  "engine (docs/model.md, Thrust level)",
                  cd0, kLowestPublishedCleanCd0, fit.map.thrust_factor, where.c_str(), best->factor,
                  best->engine.c_str(), best->factor);
  else
    std::snprintf(buf, sizeof buf,
                  "C_D0 %.4f lies below the lowest published clean C_D0 (%.3f) with the thrust level f = %.3f of %s: "
                  "a thrust level too low reads as too little drag (docs/model.md, Thrust level)",
                  cd0, kLowestPublishedCleanCd0, fit.map.thrust_factor, where.c_str());
  return buf;
}

// The climb above 10,000 ft takes the thrust level calibrated below it and
// the clean polar alone. The recorder climb needs more thrust there, by a
// share that changes with altitude (docs/results/thrust_profile.md), and
// above the critical Mach the wave drag grows with Mach as the lift
// coefficient does, so a fit reads both as induced drag.
std::string HighClimbWarning(const TypeFit& fit) {
  int n = 0;
  for (const trajectory::FlightSeries& s : fit.model.flights) n += s.phase == trajectory::FlightPhase::kClimbHigh;
  if (n == 0) return {};
  return std::to_string(n) + " series climb above 10,000 ft, fitted with the thrust level calibrated below it and "
         "without wave drag: recorder climbs need more thrust there than the calibration gives, by a share that "
         "changes with altitude (docs/results/thrust_profile.md), and wave drag "
         "above the critical Mach reads as induced drag, so the climb-high biases C_D0 and e (compare the phases "
         "alone in phase_sets; docs/model.md, Whole flights)";
}

// A thrust level sampled beside idle descents. In the climb the level trades
// against the mass, and the descent, which measures only the lift-to-drag
// ratio, adds its trajectory prior's pull on the mass through the tie: on
// simulated whole flights the level and the masses then come out high
// together (docs/results/descent_mass.md).
std::string SampledLevelWarning(const TypeFit& fit) {
  if (fit.model.thrust_level_block < 0 || !fit.model.has_idle_descent()) return {};
  bool all_masses_known = fit.model.options.use_recorded_mass;
  for (size_t f = 0; f < fit.model.flights.size() && all_masses_known; ++f)
    all_masses_known = std::isfinite(model::RecordedStartMass(fit.model, static_cast<int>(f)));
  if (all_masses_known) return {};  // known masses identify the level (a calibration run)
  return "the thrust level is sampled beside idle descents: in the climb it trades against the masses, and the "
         "descents, which measure the lift-to-drag ratio only, pull the masses and with them the level up together "
         "(docs/results/descent_mass.md); hold the level at its calibration (the default) or use known masses";
}

}  // namespace

std::vector<Finding> MapWarnings(const TypeFit& fit, const Posterior* posterior) {
  std::vector<Finding> out;
  for (const Finding& w : fit.map.warnings)
    if (!(HasDraws(posterior) && w.code == FindingCode::kEOnPriorBound)) out.push_back(w);
  if (std::string w = LowCd0ThrustWarning(fit, posterior); !w.empty())
    out.push_back({FindingCode::kLowCd0UncalibratedThrust, std::move(w), "cd0"});
  if (std::string w = HighClimbWarning(fit); !w.empty()) out.push_back({FindingCode::kHighClimbUnmodelled, std::move(w), "e"});
  if (std::string w = SampledLevelWarning(fit); !w.empty())
    out.push_back({FindingCode::kSampledLevelWithDescents, std::move(w), "thrust_factor"});
  return out;
}

std::vector<std::string> MapNotes(const TypeFit& fit, const Posterior* posterior) {
  std::vector<std::string> out;
  if (!HasDraws(posterior)) return out;
  if (Contains(fit.map.warnings, FindingCode::kEOnPriorBound)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "the MAP of e lies on a bound of its prior (%.3f) while its posterior mean is %.3f: along the "
                  "C_D0-k ridge the mode is not typical of the posterior; use the posterior",
                  fit.map.e, posterior->e.mean);
    out.push_back(buf);
  }
  return out;
}

std::vector<std::string> PolarCaveats(const TypeFit& fit, const Posterior* posterior) {
  std::vector<std::string> out;
  const bool draws = HasDraws(posterior);
  const MapResult& m = fit.map;
  if (!m.converged) out.push_back("MAP not converged");
  if (posterior && posterior->interrupted) out.push_back("sampling interrupted");
  // C_D0's 5 % quantile below 0.001, from the draws or from the Laplace approximation.
  const double laplace_q05 = m.laplace.ok ? m.cd0 - 1.645 * m.laplace.cd0_sd : m.cd0;
  if (draws ? posterior->cd0_piled_at_zero() : laplace_q05 < 1e-3) out.push_back("C_D0 piled at 0");
  if (draws ? posterior->e_piled_at_bound() : m.e_on_prior_bound) out.push_back("e on a prior bound");
  const Identifiability id = AssessIdentifiability(fit, posterior);
  if (!std::isfinite(id.e_contraction) || id.e_contraction < 0.5) out.push_back("e prior-dominated");
  if (draws) {
    bool high = false, missing = false;
    for (const auto* s : {&posterior->cd0, &posterior->k, &posterior->e}) {
      high |= std::isfinite(s->rhat) && s->rhat > 1.01;
      missing |= !std::isfinite(s->rhat);
    }
    if (high) out.push_back("R-hat above 1.01");
    if (missing) out.push_back("R-hat not available");
    int divergences = 0;
    for (const auto& c : posterior->chains) divergences += c.divergences;
    if (divergences > 0) out.push_back("divergent transitions");
  }
  if (static_cast<int>(fit.flight_indices.size()) < kFewFlights) out.push_back("few flights");
  if (!LowCd0ThrustWarning(fit, posterior).empty()) out.push_back("C_D0 low: thrust level not calibrated");
  return out;
}

}  // namespace ste::fit
