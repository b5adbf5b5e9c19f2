// ste_sim's command line as a library call: the options read into a
// services::SimRun with the tool's messages and exit codes (shared by the
// tool's main and the Python package's ste.simulate).
#pragma once

#include <string>
#include <vector>

#include "ste/services/sim_run.h"

namespace ste::cli {

struct SimCommandLine {
  int exit_code = -1;    // -1: the run goes on; otherwise the exit code (0 after --help or --version)
  std::string message;   // the help or version text, or why an option is bad
  services::SimRun run;  // the run when exit_code is -1
};

// Reads ste_sim's options from `args` (without the program's name).
SimCommandLine ParseSimCommandLine(const std::vector<std::string>& args);

}  // namespace ste::cli
