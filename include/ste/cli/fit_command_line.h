// ste_fit's command line as a library call: the options read and validated
// into a services::FitRun with the tool's own messages and exit codes. The
// tool's main and the Python package (whose keyword arguments are these
// options) share it, so both accept the same options with the same checks.
//
//   cli::FitCommandLine parsed = cli::ParseFitCommandLine({"--draws", "500", "climb.csv"});
//   if (parsed.exit_code >= 0) { std::cerr << parsed.message; return parsed.exit_code; }
//   return services::RunFit(parsed.run, std::cout, std::cerr);
#pragma once

#include <string>
#include <vector>

#include "ste/services/fit_run.h"

namespace ste::cli {

struct FitCommandLine {
  // -1: the run goes on; otherwise the exit code (0 after --help or --version).
  int exit_code = -1;
  // What the tool prints before exiting: the help or version text (exit 0),
  // or "ste_fit: <why>" lines for a bad option (exit 64 or 78).
  std::string message;
  services::FitRun run;  // the validated run when exit_code is -1
};

// Reads ste_fit's options from `args` (without the program's name). With
// `inputs_in_memory` the flights come in FitRequest::texts as well, so a run
// without input arguments is not refused. A calibration file named by
// --thrust-calibration is read here. run.command_line is "ste_fit" and the
// arguments.
FitCommandLine ParseFitCommandLine(const std::vector<std::string>& args, bool inputs_in_memory = false);

}  // namespace ste::cli
