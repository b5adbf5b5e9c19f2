#include "ste/services/fit_run.h"
#include "ste/services/exit_codes.h"

#include <chrono>
#include <optional>

#include "ste/fit/openap_export.h"
#include "ste/fit/phase_table.h"
#include "ste/fit/polar_comparison.h"
#include "ste/fit/report.h"
#include "ste/fit/thrust_calibration_record.h"
#include "ste/io/atomic_file.h"
#include "ste/io/errors.h"
#include "ste/io/manifest.h"
#include "ste/io/output_directory.h"
#include "ste/io/progress.h"
#include "ste/mcmc/stan_csv.h"
#include "ste/plots/fit_plots.h"

namespace ste::services {
namespace {

int Fail(std::ostream& err, int code, const std::string& msg) {
  err << "ste_fit: " << msg << "\n";
  return code;
}

// The all-phase drag-polar row of a type: the posterior if sampled, else the
// MAP; a MAP that did not converge (often the prior itself) is no polar, and
// its row has no numbers.
fit::PhaseRow DragPolarRow(const fit::TypeFit& tf, const fit::Posterior* post) {
  const int n_flights = static_cast<int>(tf.flight_indices.size());
  fit::PhaseRow row =
      post && post->draws_per_chain >= 4
          ? fit::MakePhaseRow(tf.aircraft, post->cd0.mean, post->cd0.sd, post->k.mean, post->k.sd, post->e.mean,
                              post->e.sd, n_flights, {}, fit::EstimateSource::kPosterior)
      : tf.map.converged ? fit::MakePhaseRow(tf.aircraft, tf.map.cd0, tf.map.laplace.cd0_sd, tf.map.k,
                                             tf.map.laplace.k_sd, tf.map.e, tf.map.laplace.e_sd, n_flights, {}, fit::EstimateSource::kMap)
                         : fit::MakePhaseRow(tf.aircraft, NAN, NAN, NAN, NAN, NAN, NAN, n_flights, {},
                                             fit::EstimateSource::kFailed);
  for (const auto& caveat : fit::PolarCaveats(tf, post))
    row.warning += (row.warning.empty() ? "" : "; ") + caveat;
  return row;
}

// The posterior of one type, sampled with a progress bar (stopped by `stop`).
std::unique_ptr<fit::Posterior> Sample(const fit::TypeFit& tf, const std::string& typecode,
                                       const mcmc::SamplerOptions& sampler, io::ProgressMode mode,
                                       const std::atomic<bool>* stop, const io::ProgressObserver& observer) {
  io::ProgressBar bar("ste_fit " + typecode + " sampling", sampler.chains, mode);
  if (observer) bar.Observe(observer);
  const int warmup = sampler.warmup;
  auto progress = [&bar, warmup](int chain, int it, int total, mcmc::Phase) {
    bar.Update(chain, it, total, it <= warmup ? "warmup" : "sample");
  };
  auto post = std::make_unique<fit::Posterior>(fit::SamplePosterior(tf.model, tf.map, sampler, progress, stop));
  bar.Finish();
  return post;
}

// An interrupted type: its draws so far are kept, and the types after it are
// written with their MAP points (found before any sampling), unsampled.
void ReportInterruption(std::ostream& err, const std::string& typecode, const fit::Posterior* post, bool sampling) {
  if (post) {
    err << "ste_fit: interrupted; the draws made so far are saved and marked incomplete";
    // chains stopped at different draws: all are cut to the shortest (equal lengths)
    err << ", every chain cut to the " << post->draws_per_chain << " draws all chains completed (completed:";
    for (int n : post->draws_completed) err << " " << n;
    err << ")\n";
  } else if (sampling) {
    err << "ste_fit: type " << typecode << ": interrupted before sampling; its MAP result is written\n";
  }
}

// One type's files in `dir`: steps, draws, summary and the plots.
void WriteTypeOutputs(std::ostream& out_text, std::ostream& err, const std::string& dir, const std::string& typecode,
                      const FitRun& p, const fit::FitRequest& req,
                      const fit::LoadResult& loaded, const fit::TypeFit& tf, const fit::RunInfo& run,
                      const fit::Posterior* post, io::OutputDirectory* out) {
  fit::WriteStepsCsv(tf, out->Path(dir + "/steps.csv"));
  if (post)
    for (size_t c = 0; c < post->values.size(); ++c)
      mcmc::WriteStanCsvWithConfig(out->Path(dir + "/draws_" + std::to_string(c + 1) + ".csv"),
                                   fit::PosteriorStanCsv(*post, static_cast<int>(c), "ste_" + typecode,
                                                         fit::FlightNames(tf)));
  io::WriteFileAtomically(out->Path(dir + "/summary.json"), fit::SummaryJson(req, loaded, tf, run, post));
  if (p.plots) {  // an extra: a failure is reported, the fit's exit code stays
    const fit::PlotResult pr = fit::WritePlots(tf, post, out->Directory(dir));
    if (!p.quiet)
      for (const auto& f : pr.files) out_text << "  plot " << out->FinalPath(f) << "\n";
    if (!pr.error.empty()) err << "ste_fit: plots: " << pr.error << "\n";
  }
}

// The run's tables over all types: the drag-polar table and its comparison
// with published polars, the thrust calibration and the OpenAP export. Returns
// an exit code other than 0 when a requested table cannot be written.
int WriteRunTables(std::ostream& out_text, std::ostream& err, const FitRun& p,
                   const std::vector<fit::PhaseRow>& phase_rows,
                   const std::vector<aircraft::ThrustCalibration>& calibration_records,
                   const aircraft::AircraftDatabase& db, std::optional<io::OutputDirectory>& out) {
  const FitRun& cli = p;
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
      const std::string why = "--write-thrust-calibration: no type could be calibrated; " + cli.write_calibration + " not written";
      if (p.failure) *p.failure = RunFailure{io::ErrorKind::kData, "", 0, 0, why};
      return Fail(err, services::kExitData, why);
    }
    io::WriteFileAtomically(staged(cli.write_calibration), aircraft::ThrustCalibrationCsv(calibration_records));
    if (!cli.quiet) out_text << "  thrust calibration " << cli.write_calibration << "\n";
  }
  if (!cli.export_openap.empty() && !phase_rows.empty()) {
    io::MakeDirectories(out ? out->Directory(cli.export_openap) : cli.export_openap);
    for (const auto& row : phase_rows) {
      if (row.source == fit::EstimateSource::kFailed) {
        err << "ste_fit: type " << row.typecode << ": no OpenAP drag polar written: its fit failed\n";
        continue;
      }
      const std::string path = cli.export_openap + "/" + fit::OpenapDragPolarFileName(row.typecode);
      const std::string name = db.Has(row.typecode) ? db.Find(row.typecode).name : "";
      io::WriteFileAtomically(staged(path), fit::OpenapDragPolarYaml(row, name, "ste_fit " STE_VERSION));
      if (!cli.quiet) out_text << "  OpenAP drag polar " << path << "\n";
    }
  }
  return 0;
}

}  // namespace

int RunFit(const FitRun& p, std::ostream& out_text, std::ostream& err) {
  const auto t0 = p.started;
  // A failure: on `err`, and kept in p.failure for a program that asked for it.
  auto fail = [&p, &err](int code, io::ErrorKind kind, const std::string& msg, const std::string& file = "",
                         int line = 0, int column = 0) {
    if (p.failure) *p.failure = RunFailure{kind, file, line, column, msg};
    return Fail(err, code, msg);
  };
  const FitRun& cli = p;
  fit::FitRequest req = p.req;
  auto stopped = [&p] { return p.stop && p.stop->load(); };
  aircraft::AircraftDatabase db;  // the built-in tables with --aircraft and --engines laid over them
  std::optional<io::OutputDirectory> out;  // --out: locked, written through a staging directory
  try {
    db = aircraft::AircraftDatabase::Builtin().WithFiles(cli.aircraft_file, cli.engines_file);
    if (!cli.out_dir.empty()) out.emplace(cli.out_dir, "ste_fit", cli.force);
  } catch (const io::DataError& e) {
    return fail(services::ExitCodeFor(e), e.kind(), e.what(), e.file(), e.line(), e.column());
  }
  req.aircraft_db = &db;
  if (!req.type_override.empty() && !db.Has(req.type_override)) {
    try {
      db.Find(req.type_override);
    } catch (const aircraft::UnknownAircraftError& e) {
      return fail(services::kExitConfig, io::ErrorKind::kConfig, e.what());
    }
  }

  try {
    // --manifest names a manifest: report it as one (not as a trajectory without columns).
    if (!cli.manifest.empty() && !io::IsManifest(cli.manifest)) io::ReadManifest(cli.manifest);
    fit::LoadResult loaded = fit::LoadFlights(req);
    if (loaded.flights.empty()) {  // e.g. an empty directory: nothing to read is "no input", not bad data
      std::string args;
      for (const auto& a : req.inputs) args += (args.empty() ? "" : ", ") + a;
      for (const auto& n : loaded.notes) err << "ste_fit: " << n << "\n";
      return fail(services::kExitNoInput, io::ErrorKind::kNoInput, "no trajectory files found in " + args);
    }
    int first_error = 0;
    for (const auto& f : loaded.flights)
      if (f.usable && !cli.quiet) {  // input findings (units, gaps, ...) the human summary does not show
        for (const auto& w : f.series.warnings) err << "ste_fit: warning: " << f.file << ": " << w << "\n";
      } else if (!f.usable) {
        err << "ste_fit: skipped " << f.error << "\n";
        if (!first_error) first_error = services::ExitCodeFor(f.error_kind);
      }
    std::vector<fit::TypeGroup> groups = fit::GroupByType(loaded);
    if (groups.empty()) {
      const fit::FlightInput* first = nullptr;  // the first skipped flight says why
      for (const auto& f : loaded.flights)
        if (!f.usable && !first) first = &f;
      if (p.failure && first)
        *p.failure = RunFailure{first->error_kind, first->file, first->error_line, first->error_column, first->error};
      return Fail(err, first_error ? first_error : services::kExitData, "no usable flight in the input");
    }
    int failed_types = 0, last_code = 0;
    std::vector<fit::PhaseRow> phase_rows;
    std::vector<aircraft::ThrustCalibration> calibration_records;
    // MAP points of all types, several types at a time; then sampling and
    // output type by type (the chains of one type use the cores).
    const io::ProgressMode progress_mode = cli.quiet ? io::ProgressMode::kOff : p.progress_bars;
    io::ProgressBar map_bar("ste_fit MAP", 1, progress_mode);
    if (p.progress) map_bar.Observe(p.progress);
    auto map_progress = [&](int done, int total, const std::string& type) {
      map_bar.Update(0, done, total, type + " done");
    };
    std::vector<fit::TypeOutcome> outcomes = fit::FitTypes(loaded, groups, req, cli.jobs, map_progress);
    map_bar.Finish();
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const auto& g = groups[gi];
      if (!outcomes[gi].ok) {
        err << "ste_fit: type " << g.typecode << ": " << outcomes[gi].error << "\n";
        ++failed_types;
        last_code = services::ExitCodeFor(outcomes[gi].error_kind);
        if (p.failure) *p.failure = RunFailure{outcomes[gi].error_kind, "", 0, 0, "type " + g.typecode + ": " + outcomes[gi].error};
        continue;
      }
      fit::TypeFit& tf = outcomes[gi].fit;
      fit::RunInfo run;
      run.version = STE_VERSION;
      run.command_line = p.command_line;
      run.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::unique_ptr<fit::Posterior> post;
      if (req.sample && !stopped()) post = Sample(tf, g.typecode, req.sampler, progress_mode, p.stop, p.progress);
      run.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      run.interrupted = stopped();
      if (!cli.quiet) out_text << fit::HumanSummary(loaded, tf, post.get());
      if (out) {
        const std::string dir = groups.size() == 1 ? cli.out_dir : cli.out_dir + "/" + g.typecode;
        WriteTypeOutputs(out_text, err, dir, g.typecode, p, req, loaded, tf, run, post.get(), &*out);
      }
      if (!cli.write_calibration.empty()) {
        std::string why_not;
        if (auto rec = fit::CalibrationRecord(tf, post.get(), &why_not))
          calibration_records.push_back(*rec);
        else
          err << "ste_fit: type " << g.typecode << ": no thrust calibration record: " << why_not << "\n";
      }
      phase_rows.push_back(DragPolarRow(tf, post.get()));
      if (run.interrupted) ReportInterruption(err, g.typecode, post.get(), req.sample);
      if (!tf.map.converged) {
        ++failed_types;
        last_code = services::kExitSoftware;
        err << "ste_fit: type " << g.typecode << ": the MAP solve did not converge (" << tf.map.termination
                  << "); results written are marked converged=false\n";
        if (p.failure)
          *p.failure = RunFailure{io::ErrorKind::kInternal, "", 0, 0,
                                       "type " + g.typecode + ": the MAP solve did not converge (" + tf.map.termination + ")"};
      }
    }
    if (const int rc = WriteRunTables(out_text, err, p, phase_rows, calibration_records, db, out); rc != 0) return rc;
    if (out) out->Commit();
    if (stopped()) return services::kExitInterrupted;
    if (failed_types) return last_code;
    return 0;
  } catch (const io::DataError& e) {
    return fail(services::ExitCodeFor(e), e.kind(), out ? out->Shown(e.what()) : std::string(e.what()), e.file(),
                e.line(), e.column());
  } catch (const std::invalid_argument& e) {
    return fail(services::kExitConfig, io::ErrorKind::kConfig, e.what());
  } catch (const std::exception& e) {
    if (const std::string resource = io::ResourceFailure(e); !resource.empty())
      return fail(services::kExitOsError, io::ErrorKind::kResource, resource);
    return fail(services::kExitSoftware, io::ErrorKind::kInternal, std::string("internal error: ") + e.what());
  }
}

}  // namespace ste::services
