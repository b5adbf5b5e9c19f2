// What ste_fit does, as one library call: read the flights, fit each type's
// MAP point (several types at a time), sample its posterior, print the human
// summary, and write each type's steps.csv, draws, summary.json (and plots)
// and the run's drag-polar tables, thrust calibration and OpenAP export into
// the output directory whole or not at all. The tool parses its options into a
// FitRun and returns what RunFit returns.
//
//   services::FitRun run;
//   run.req.inputs = {"data/examples/B744_7c4779_202007220528_climb.csv"};
//   run.out_dir = "out/b744";
//   const int code = services::RunFit(run, std::cout, std::cerr);
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <ostream>
#include <string>

#include "ste/fit/pipeline.h"
#include "ste/io/errors.h"
#include "ste/io/progress.h"
#include "ste/services/run_failure.h"

namespace ste::services {

struct FitRun {
  fit::FitRequest req;          // inputs (files, folders, manifests), model, sampler; validated by the caller
  std::string manifest;         // a manifest among the inputs, checked to be one
  std::string out_dir;          // "" prints the summary only
  std::string aircraft_file, engines_file;  // tables laid over the built-in ones ("" none)
  std::string export_openap;    // a folder for OpenAP drag-polar YAML files ("" none)
  std::string write_calibration;  // a thrust calibration CSV to write ("" none)
  bool plots = false, quiet = false, force = false;
  int jobs = 0;                 // types fitted at a time (0: as the cores allow)
  std::string command_line;     // recorded in summary.json
  // A calibration table read from a user's file (--thrust-calibration FILE),
  // owned here for req.thrust_calibration to point to.
  std::shared_ptr<const aircraft::ThrustCalibrationTable> calibration_table;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  // Set (by a signal handler) to stop: sampling ends at the next iteration,
  // what exists is written and marked interrupted, exit 130. nullptr: never.
  const std::atomic<bool>* stop = nullptr;
  // Told each stage's progress (the MAP points, each type's sampling) as well
  // as, or with quiet instead of, the bar on `err`. Empty: nothing.
  io::ProgressObserver progress;
  io::ProgressMode progress_bars = io::ProgressMode::kAuto;  // the bars on stderr (quiet: off)
  // Filled when RunFit returns non-zero: the error's kind, its file, line and
  // column where it names them, and its message. nullptr: not kept.
  RunFailure* failure = nullptr;
};

// Runs `run`: progress, warnings and errors to `err` (each line "ste_fit:
// ..."), the summaries to `out`. @return the exit code of docs/ste_fit.md.
int RunFit(const FitRun& run, std::ostream& out, std::ostream& err);

}  // namespace ste::services
