// The fitting pipeline behind `ste_fit` (and other tools): inputs -> flights
// read and preprocessed -> grouped by aircraft type -> one joint STE fit per
// type. What was used, dropped and assumed is kept for the output.
//
//   fit::FitRequest req;
//   req.inputs = {"data/examples/B744_7c4779_202007220528_climb.csv"};
//   fit::LoadResult loaded = fit::LoadFlights(req);      // never throws on a bad file
//   for (const fit::TypeGroup& group : fit::GroupByType(loaded)) {
//     fit::TypeFit tf = fit::FitType(loaded, group, req);   // MAP point + Laplace
//   }
#pragma once

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/aircraft/thrust_calibration.h"
#include "ste/fit/map_fit.h"
#include "ste/io/trajectory_csv.h"
#include "ste/mcmc/run.h"
#include "ste/model/ste_model.h"
#include "ste/fit/descent_check.h"
#include "ste/fit/phase_sets.h"
#include "ste/trajectory/phases.h"
#include "ste/trajectory/preprocess.h"

namespace ste::fit {

// A flight given as CSV text in memory rather than as a file (a program's
// table, such as the Python package's DataFrames): read by the same reader as
// a file, so its columns, units and errors are a file's; `name` stands for the
// file name in every output and message.
struct TextInput {
  std::string name;
  std::string text;
  std::string typecode;  // as a manifest's typecode column: used when the text has none ("" none)
};

struct FitRequest {
  std::vector<std::string> inputs;  // files, directories, manifests
  std::vector<TextInput> texts;     // flights in memory, read after the inputs
  std::string type_override;        // --type: used when a file has no typecode (or to force one)
  aircraft::EngineChoice engine_choice = aircraft::EngineChoice::kDefault;
  std::string engine_name;          // --engine NAME (overrides engine_choice)
  // Aircraft and engine tables (e.g. the built-in ones with a user's file laid
  // over them: AircraftDatabase::WithFiles); null: the built-in tables. Must
  // outlive the calls that take the request.
  const aircraft::AircraftDatabase* aircraft_db = nullptr;
  const aircraft::AircraftDatabase& database() const {
    return aircraft_db ? *aircraft_db : aircraft::AircraftDatabase::Builtin();
  }
  io::CsvReadOptions csv;
  trajectory::PreprocessOptions preprocess;
  // The phases of each flight to fit (--phases). {kClimb}: the paper's window,
  // found by preprocess's climb search. Any other set cuts each file into its
  // phases (trajectory::SegmentPhases) and fits every segment of a requested
  // phase lasting at least min_segment_s, or spanning min_segment_span_m of
  // altitude, as a series of its own, the series of one file tied by their
  // masses (model::SegmentBurn). The climb is then the climbing runs within the
  // paper's window, without its level-offs. The span keeps a light aircraft's
  // climb through the whole window, which at 4,000 ft/min takes under 120 s;
  // the duration keeps a slow one; a fragment at a band edge has neither.
  // Supported: climb, climb-high, descent, descent-low.
  std::vector<trajectory::FlightPhase> phases = {trajectory::FlightPhase::kClimb};
  trajectory::PhaseOptions phase_options;
  double min_segment_s = 120.0;
  double min_segment_span_m = 3000.0 * units::kFoot_m;
  // Whether a segment of a phase is long enough to be a series of its own.
  bool SegmentQualifies(const trajectory::PhaseSegment& seg) const {
    return seg.duration_s() >= min_segment_s || std::fabs(seg.altitude_end_m - seg.altitude_start_m) >= min_segment_span_m;
  }
  bool whole_flight() const {
    return !(phases.size() == 1 && phases.front() == trajectory::FlightPhase::kClimb);
  }
  // What a file's fuel-flow column holds (--fuel-flow). Recorder exports give
  // it per engine or as the total and seldom say which; a factor of two in the
  // burn is not guessed, so an unstated convention leaves the column unused,
  // with a warning. Stated, the recorded burn sets each series' mass loss and
  // ties the masses of one flight's phases (model::RecordedBurn).
  enum class FuelFlowConvention { kUnstated, kIgnore, kTotal, kPerEngine };
  FuelFlowConvention fuel_flow = FuelFlowConvention::kUnstated;
  model::ModelOptions model;
  MapOptions map;
  mcmc::SamplerOptions sampler;
  bool sample = true;  // false: MAP only
  // Keep flights that repeat another flight's climb (DuplicateClimb); by
  // default the later one in input order is skipped.
  bool keep_duplicates = false;
  // Let manifests name absolute paths and paths outside their folder (io::ReadManifest).
  bool allow_outside_manifest = false;
  // The thrust level of each type (model::ThrustLevel), by default from the
  // engine's row of the calibration table (null: the built-in
  // data/thrust_calibration.csv; the table must outlive the calls). kNone: the
  // uncalibrated maximum-climb thrust, f = 1 (the physics of ste_sim); kPrior:
  // thrust_factor_prior for every type. model.thrust_level is overwritten.
  // With the calibration f is held at the record's factor unless
  // sample_calibrated_level: on climbs alone a free f follows the shape of the
  // thrust model's speed dependence rather than its level (docs/model.md).
  enum class ThrustSource { kCalibration, kNone, kPrior };  // ToString: "calibration", "none", "prior"
  ThrustSource thrust_source = ThrustSource::kCalibration;
  bool sample_calibrated_level = false;
  const aircraft::ThrustCalibrationTable* thrust_calibration = nullptr;
  model::ThrustLevel thrust_factor_prior;
  const aircraft::ThrustCalibrationTable& calibration() const {
    return thrust_calibration ? *thrust_calibration : aircraft::ThrustCalibrationTable::Builtin();
  }
};

const char* ToString(FitRequest::ThrustSource source);

// "total", "per-engine", "ignore" -> the convention; false otherwise.
bool ParseFuelFlowConvention(const std::string& text, FitRequest::FuelFlowConvention* convention);

// "climb,descent" -> {kClimb, kDescent}: the phases the model has a thrust for
// (climb, climb-high, descent, descent-low), each once. false with *why
// naming the bad entry otherwise.
bool ParsePhases(const std::string& text, std::vector<trajectory::FlightPhase>* phases, std::string* why);

// Which thrust level a type's fit used and why (summary.json "thrust_calibration").
struct ThrustLevelChoice {
  FitRequest::ThrustSource source = FitRequest::ThrustSource::kCalibration;
  std::string table;         // the calibration table's name (source kCalibration)
  aircraft::ThrustCalibration record;  // the row used (source kCalibration)
  bool engine_matched = false;  // the engine has a row of its own (else the "*" row)
  model::ThrustLevel level;
  std::string note;          // one sentence for the assumptions and the output
};
// The thrust level of an aircraft under the request. @throw std::invalid_argument
// when the table has neither the engine nor a "*" row.
ThrustLevelChoice ChooseThrustLevel(const aircraft::AircraftSpec& aircraft, const FitRequest& req);

// One input file, or one phase segment of a whole-flight file, and what became of it.
struct FlightInput {
  std::string file;
  trajectory::FlightPhase phase = trajectory::FlightPhase::kClimb;
  std::string typecode;        // resolved type (file, manifest or --type)
  bool usable = false;
  std::string error;           // why it was skipped
  io::ErrorKind error_kind = io::ErrorKind::kNone;  // the error's kind when skipped
  int error_line = 0, error_column = 0;  // where in the file, when the error names it (0: not applicable)
  trajectory::FlightSeries series;
  int rows_read = 0;
  // The phases with a thrust model that the file holds a segment of (one
  // that --phases would fit), in time order of their first segment: a climb
  // file lists climb alone; a whole flight also climb-high and descent, which
  // a climb-only fit leaves unused (the summary then says so).
  std::vector<trajectory::FlightPhase> phases_in_file;
};

struct LoadResult {
  std::vector<FlightInput> flights;  // in input order
  std::vector<std::string> notes;    // e.g. files in a directory that are not trajectories
  double read_seconds = 0, preprocess_seconds = 0;
};

// Reads and preprocesses every input; errors of one file are recorded in its
// FlightInput, not thrown. When the type is known, the lift check of preprocessing
// uses its wing area and OEW. A --type that differs from the file's typecode wins,
// with a warning saying so. @throw io::DataError only when the input list itself
// cannot be formed (a missing argument, a broken manifest).
LoadResult LoadFlights(const FitRequest& req);

// Whether two preprocessed flights are the same climb: identical content (the
// same grid start, step, and observed altitudes: a copied file, with or without
// icao24), or the same non-empty icao24 (case-insensitive) and climb windows that
// overlap by more than half of the shorter one (e.g. a full-flight file and the
// climb file cut from it). One climb given twice would count twice in a joint fit
// and in every score.
bool DuplicateClimb(const trajectory::FlightSeries& a, const trajectory::FlightSeries& b);
// The content part of DuplicateClimb: the same grid start, step and observed altitudes.
bool SameClimbContent(const trajectory::FlightSeries& a, const trajectory::FlightSeries& b);

struct TypeGroup {
  std::string typecode;
  std::vector<int> flight_indices;  // into LoadResult::flights
};
// Groups usable flights by type, types sorted by name.
std::vector<TypeGroup> GroupByType(const LoadResult& loaded);

struct TypeFit {
  std::string typecode;
  aircraft::AircraftSpec aircraft;
  std::vector<int> flight_indices;
  model::SteModel model;
  MapResult map;
  ThrustLevelChoice thrust;
  std::vector<std::string> assumptions;
  // Whole flights of more than one phase: each phase alone and the joint fit (FitPhaseSets).
  std::vector<PhaseSetFit> phase_sets;
  // Idle descents: the runs of drag the polar cannot explain, cut before the final MAP (CheckDescents).
  DescentCheck descent_check;
};

// Builds the model of one type and finds its MAP point.
// @throw aircraft::UnknownAircraftError for a type not in the database.
TypeFit FitType(const LoadResult& loaded, const TypeGroup& group, const FitRequest& req);

// One type's MAP fit, or why it failed (an unknown type, invalid options).
struct TypeOutcome {
  bool ok = false;
  std::string error;
  io::ErrorKind error_kind = io::ErrorKind::kNone;
  TypeFit fit;
};
// Fits every group's MAP point, `jobs` types at a time in threads (0: one per
// core); one type failing does not stop the others. Results in group order.
// `progress(done, total, typecode)` is called (serialised) after each type.
std::vector<TypeOutcome> FitTypes(const LoadResult& loaded, const std::vector<TypeGroup>& groups,
                                  const FitRequest& req, int jobs,
                                  const std::function<void(int, int, const std::string&)>& progress = {});

// One name per flight, the same in every output (the printed summary,
// summary.json, steps.csv, the draws' comments): the file's name without its
// directory and its .csv / .csv.gz / .gz ending, followed by "#<n>" where
// several files give the same stem (n = the flight's 1-based position, as in the
// draws' mass_flight.<n>).
// suffixes[i], if given, is appended to file i's stem (a whole flight's phase, ":descent").
std::vector<std::string> FlightNames(const std::vector<std::string>& files,
                                     const std::vector<std::string>& suffixes = {});
// The names of a fit's flights, in its order.
std::vector<std::string> FlightNames(const TypeFit& fit);

// Resolves the aircraft of a type with the request's engine choice.
aircraft::AircraftSpec ResolveAircraft(const std::string& typecode, const FitRequest& req);

struct Posterior;

// Prior-to-posterior contraction 1 - var_post / var_prior of C_D0 and e (0: the
// data say nothing beyond the prior, 1: the data determine the value), from the
// posterior draws when there are any, else from the Laplace approximation (NaN
// if neither is available). `source` says which ("posterior", "laplace").
struct Identifiability {
  double cd0_contraction = NAN, e_contraction = NAN;
  std::string source;
  std::string verdict;  // one sentence for the output
};
Identifiability AssessIdentifiability(const TypeFit& fit, const Posterior* posterior = nullptr);

// The MAP's warnings that still hold once a posterior exists: the MAP of e on a
// bound of its prior is then a note, not a warning, because the posterior (which
// averages over the C_D0-k ridge the MAP lies on) is the estimate and carries
// its own check for draws piled against a bound.
std::vector<Finding> MapWarnings(const TypeFit& fit, const Posterior* posterior);
// The MAP notes the posterior turns warnings into (see MapWarnings).
std::vector<std::string> MapNotes(const TypeFit& fit, const Posterior* posterior);

// Why a type's polar is not one to trust, as short phrases for the drag-polar
// table's warning column (empty when nothing is wrong): "MAP not converged",
// "sampling interrupted", "C_D0 piled at 0" (5 % quantile below 0.001, from the
// draws or the Laplace approximation), "e on a prior bound", "e prior-dominated"
// (contraction below 0.5, see AssessIdentifiability), "R-hat above 1.01" or
// "R-hat not available" (C_D0, k or e), "divergent transitions", "few flights"
// (fewer than kFewFlights), "C_D0 low: thrust level not calibrated" (C_D0 below
// the lowest published clean C_D0, 0.012, with f = 1 from --thrust-calibration
// none or the default row of an engine without a calibration; MapWarnings has
// the sentence).
std::vector<std::string> PolarCaveats(const TypeFit& fit, const Posterior* posterior);

}  // namespace ste::fit
