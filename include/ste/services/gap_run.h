// What ste_gap does, as one library call: read the flights, diagnose each
// type's sim-to-real gap (gap::Diagnose) with the wind checks, the held-out
// check and the plots when asked, or run the blind study, and write gap.json,
// report.md (and holdout.json, validation.json, validation.md) into the output
// directory whole or not at all. The tool parses its options into a GapRun and
// returns what RunGap returns.
//
//   services::GapRun run;
//   run.inputs = {"data/examples/"};
//   run.out_dir = "out/gap";
//   const int code = services::RunGap(run, std::cout, std::cerr);
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "ste/fit/pipeline.h"
#include "ste/gap/diagnose.h"
#include "ste/gap/holdout.h"
#include "ste/gap/validate.h"
#include "ste/services/run_failure.h"

namespace ste::services {

struct GapRun {
  std::vector<std::string> inputs;  // trajectory files, folders or manifests
  std::string manifest;             // a manifest besides them
  std::string out_dir;              // required
  std::string aircraft_file, engines_file;  // tables laid over the built-in ones ("" none)
  bool quiet = false;     // nothing but errors
  bool force = false;     // write into an out_dir that holds files ste_gap did not write
  bool validate = false;  // the blind study (with inputs, the held-out check on them too)
  bool plots = false;     // PNG plots beside report.md (gnuplot)
  bool holdout = false;   // the held-out check per type with two or more flights
  int holdout_folds = gap::HoldoutOptions().folds;
  gap::GapOptions go;     // its preprocess is the request's (RunGap sets it)
  gap::ValidateOptions vo;
  fit::FitRequest req;    // the base model and the thrust level's source; flights in memory in req.texts
  bool inputs_in_memory = false;  // flights come in req.texts, so none need be named
  // A calibration table read from a user's file, owned here for req.thrust_calibration.
  std::shared_ptr<const aircraft::ThrustCalibrationTable> calibration_table;
  RunFailure* failure = nullptr;  // filled when RunGap fails (nullptr: not kept)
};

// Runs `run`: progress and errors to `err` (each line "ste_gap: ..."), the
// summaries to `out`. @return the exit code of docs/ste_gap.md (0, 64, 65,
// 66, 70, 71, 73, 78).
int RunGap(GapRun run, std::ostream& out, std::ostream& err);

}  // namespace ste::services
