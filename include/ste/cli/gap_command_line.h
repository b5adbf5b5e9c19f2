// ste_gap's command line as a library call: the options read and validated
// into a services::GapRun with the tool's messages and exit codes (shared by
// the tool's main and the Python package's ste.gap).
#pragma once

#include <string>
#include <vector>

#include "ste/services/gap_run.h"

namespace ste::cli {

struct GapCommandLine {
  int exit_code = -1;    // -1: the run goes on; otherwise the exit code (0 after --help or --version)
  std::string message;   // the help or version text, or "ste_gap: <why>"
  services::GapRun run;  // the validated run when exit_code is -1 (its progress callback unset)
};

// Reads ste_gap's options from `args` (without the program's name). With
// `inputs_in_memory` the flights come in run.req.texts as well. A calibration
// file named by --thrust-calibration is read here and owned by the run.
GapCommandLine ParseGapCommandLine(const std::vector<std::string>& args, bool inputs_in_memory = false);

}  // namespace ste::cli
