#include "ste/services/gap_run.h"
#include "ste/services/exit_codes.h"

#include <cmath>
#include <optional>

#include "ste/gap/report.h"
#include "ste/gap/wind_check.h"
#include "ste/io/atomic_file.h"
#include "ste/io/errors.h"
#include "ste/io/manifest.h"
#include "ste/io/trajectory_csv.h"
#include "ste/io/output_directory.h"
#include "ste/plots/gap_plots.h"

namespace ste::services {
namespace {

int Fail(std::ostream& err, int code, const std::string& msg) {
  err << "ste_gap: " << msg << "\n";
  return code;
}

// Flights with TAS: the wind diagnosis of their groundspeed-only view
// (the same file read without its TAS column) against the measured wind.
void AddWindChecks(std::ostream& err, const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
                   const fit::LoadResult& loaded, const fit::TypeGroup& g, const GapRun& c,
                   const model::ModelOptions& base, gap::GapReport* r) {
  for (size_t i = 0; i < flights.size(); ++i) {
    if (!trajectory::IsAirRelative(flights[i].airspeed_source)) continue;
    const std::string& file = loaded.flights[g.flight_indices[i]].file;
    if (file == io::kStdinName) {
      err << "ste_gap: wind check of " << io::kStdinName
                << " skipped: standard input cannot be read a second time (give the file by name)\n";
      continue;
    }
    fit::FitRequest gs_req = c.req;
    gs_req.inputs = {file};
    gs_req.type_override = g.typecode;
    gs_req.preprocess.use_tas_column = false;
    const fit::LoadResult gs = fit::LoadFlights(gs_req);
    if (gs.flights.size() != 1 || !gs.flights[0].usable) {
      err << "ste_gap: wind check of " << flights[i].file << " skipped: no groundspeed-only view ("
                << (gs.flights.empty() ? "not read" : gs.flights[0].error) << ")\n";
      continue;
    }
    if (c.go.progress) c.go.progress("wind check: " + flights[i].file + " without its TAS column");
    r->wind_checks.push_back(gap::CheckWind(ac, flights, i, gs.flights[0].series, base));
  }
}

// The one-line summary of a type's diagnosis on standard output.
void PrintSummary(std::ostream& out, const std::string& typecode, const gap::GapReport& r) {
  // Without simulated reference flights (the fitted model cannot climb)
  // there is no gap to print, only the misfit.
  if (std::isfinite(r.reference.per_step))
    out << typecode << ": gap " << r.gap_before << " (reference " << r.reference.per_step << "), verdict";
  else
    out << typecode << ": misfit " << r.before.per_step << " per step (no reference), verdict";
  for (const auto& v : r.verdict) out << " " << v;
  out << ", shrink " << static_cast<int>(100 * r.shrink + 0.5) << " %";
  if (r.verdict_basis == gap::VerdictBasis::kReferencePolar)
    out << " (on the reference polar: C_D0 " << r.reference_polar.base_cd0_with_reference << " -> "
              << r.reference_polar.candidate_cd0_with_reference << " with the published prior)";
  out << ", " << r.seconds << " s\n";
  for (const auto& w : r.wind_checks)
    out << typecode << ": wind check " << w.file << ": fitted - measured mean " << w.mean_diff_mps
              << " m/s, RMS " << w.rms_diff_mps << " m/s (no-wind RMS " << w.zero_wind_rms_mps << ")\n";
}

// One type's diagnosis into `dir`: gap.json and report.md, with the plots and
// the held-out check when asked. Returns false when its base fit did not converge.
bool DiagnoseType(std::ostream& out, std::ostream& err, const aircraft::AircraftDatabase& db, const fit::LoadResult& loaded, const fit::TypeGroup& g,
                  const GapRun& c, const std::string& dir, io::OutputDirectory* outputs) {
  const auto ac = db.Find(g.typecode);
  std::vector<trajectory::FlightSeries> flights;
  for (int i : g.flight_indices) flights.push_back(loaded.flights[i].series);
  // The base model's thrust level: the calibration (default), none, or the given prior.
  const fit::ThrustLevelChoice thrust = fit::ChooseThrustLevel(ac, c.req);
  model::ModelOptions base = c.req.model;
  base.thrust_level = thrust.level;
  gap::GapReport r = gap::Diagnose(ac, flights, base, c.go);
  r.notes.insert(r.notes.begin(), gap::Note{gap::NoteCode::kBaseModel, "base model: " + thrust.note});
  const bool converged = r.verdict_basis != gap::VerdictBasis::kBaseFitFailed;
  if (!converged)
    err << "ste_gap: type " << g.typecode << ": the base fit did not converge (cost " << r.base.cost
              << "): no diagnosis; gap.json and report.md are written and say so\n";
  else
    AddWindChecks(err, ac, flights, loaded, g, c, base, &r);
  std::vector<std::string> png;
  if (c.plots) {  // an extra: a failure is reported, the diagnosis's exit code stays
    const internal::PlotResult pr = gap::WriteGapPlots(r, outputs->Directory(dir));
    png = pr.files;
    if (!pr.error.empty()) err << "ste_gap: plots: " << pr.error << "\n";
  }
  std::string md = gap::GapMarkdown(r, png);
  if (c.holdout && flights.size() >= 2) {
    gap::HoldoutOptions ho;
    ho.folds = c.holdout_folds;
    ho.gap = c.go;
    const gap::HoldoutResult h = gap::Holdout(ac, flights, base, ho);
    io::WriteFileAtomically(outputs->Path(dir + "/holdout.json"), gap::HoldoutJson(h));
    md += gap::HoldoutMarkdown(h);
    if (!c.quiet)
      out << g.typecode << ": held-out gap " << h.gap_before << " -> " << h.gap_after << ", shrink "
                << static_cast<int>(std::lround(100 * h.shrink)) << " +- "
                << static_cast<int>(std::lround(100 * h.shrink_se)) << " %\n";
  } else if (c.holdout) {
    md += "\n## Held-out check\n\nOne flight: nothing to withhold.\n";
  }
  io::WriteFileAtomically(outputs->Path(dir + "/gap.json"), gap::GapJson(r));
  io::WriteFileAtomically(outputs->Path(dir + "/report.md"), md);
  if (!c.quiet) PrintSummary(out, g.typecode, r);
  return converged;
}

}  // namespace

int RunGap(GapRun c, std::ostream& out, std::ostream& err) {
  // A failure: on `err`, and kept in c.failure for a program that asked for it.
  auto fail = [&c, &err](int code, io::ErrorKind kind, const std::string& msg, const std::string& file = "",
                         int line = 0, int column = 0) {
    if (c.failure) *c.failure = RunFailure{kind, file, line, column, msg};
    return Fail(err, code, msg);
  };
  gap::GapOptions& go = c.go;
  fit::FitRequest& req = c.req;
  go.preprocess = req.preprocess;
  std::optional<io::OutputDirectory> outputs;  // locked; written through a staging directory
  try {
    const aircraft::AircraftDatabase db = aircraft::AircraftDatabase::Builtin().WithFiles(c.aircraft_file, c.engines_file);
    outputs.emplace(c.out_dir, "ste_gap", c.force);
    if (c.validate) {
      c.vo.gap = go;
      c.vo.seed = go.seed;
      const gap::ValidationResult v = gap::RunValidation(c.vo);
      io::WriteFileAtomically(outputs->Path(c.out_dir + "/validation.json"), gap::ValidationJson(v));
      io::WriteFileAtomically(outputs->Path(c.out_dir + "/validation.md"), gap::ValidationMarkdown(v));
      if (!c.quiet) out << gap::ValidationMarkdown(v);
      if (c.inputs.empty() && c.manifest.empty()) {
        outputs->Commit();
        return 0;
      }
      c.holdout = true;  // inputs given: the held-out check on them too
    }
    req.inputs = c.inputs;
    if (!c.manifest.empty()) req.inputs.push_back(c.manifest);
    if (req.inputs.empty() && !c.inputs_in_memory)
      return fail(services::kExitUsage, io::ErrorKind::kUsage, "no input files (see --help)");
    fit::LoadResult loaded = fit::LoadFlights(req);
    int first_error = 0;
    for (const auto& f : loaded.flights)
      if (!f.usable) {
        err << "ste_gap: skipped " << f.error << "\n";
        if (!first_error) first_error = services::ExitCodeFor(f.error_kind);
      }
    const auto groups = fit::GroupByType(loaded);
    if (groups.empty()) {
      for (const auto& f : loaded.flights)  // the first skipped flight says why
        if (!f.usable) {
          if (c.failure) *c.failure = RunFailure{f.error_kind, f.file, f.error_line, f.error_column, f.error};
          break;
        }
      return Fail(err, first_error ? first_error : services::kExitData, "no usable flight in the input");
    }
    int failed = 0, failed_fits = 0;
    for (const auto& g : groups) {
      const std::string dir = groups.size() > 1 ? c.out_dir + "/" + g.typecode : c.out_dir;
      try {
        if (!DiagnoseType(out, err, db, loaded, g, c, dir, &*outputs)) ++failed_fits;
      } catch (const std::invalid_argument& e) {  // an unknown type among them
        ++failed;
        err << "ste_gap: type " << g.typecode << ": " << e.what() << "\n";
        if (c.failure) *c.failure = RunFailure{io::ErrorKind::kConfig, "", 0, 0, "type " + g.typecode + ": " + e.what()};
      }
    }
    outputs->Commit();
    if (failed) return services::kExitConfig;
    if (failed_fits && c.failure)
      *c.failure = RunFailure{io::ErrorKind::kInternal, "", 0, 0, "a base fit did not converge (gap.json says so)"};
    return failed_fits ? services::kExitSoftware : 0;
  } catch (const io::DataError& e) {
    return fail(services::ExitCodeFor(e), e.kind(), outputs ? outputs->Shown(e.what()) : std::string(e.what()), e.file(),
                e.line(), e.column());
  } catch (const std::exception& e) {
    if (const std::string resource = io::ResourceFailure(e); !resource.empty())
      return fail(services::kExitOsError, io::ErrorKind::kResource, resource);
    return fail(services::kExitSoftware, io::ErrorKind::kInternal, std::string("internal error: ") + e.what());
  }
}

}  // namespace ste::services
