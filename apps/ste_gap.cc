// ste_gap: where the kinematic STE model misses real flights, which unmodelled
// effect explains it, and how far the gap shrinks once it is added. Reads the
// options into a services::GapRun (cli::ParseGapCommandLine) and runs it (docs/ste_gap.md, docs/gap.md).
#include <iostream>
#include <string>
#include <vector>

#include "ste/cli/gap_command_line.h"
#include "ste/services/gap_run.h"

int main(int argc, char** argv) {
  ste::cli::GapCommandLine parsed = ste::cli::ParseGapCommandLine(std::vector<std::string>(argv + 1, argv + argc));
  if (parsed.exit_code >= 0) {
    (parsed.exit_code == 0 ? std::cout : std::cerr) << parsed.message;
    return parsed.exit_code;
  }
  ste::services::GapRun& run = parsed.run;
  if (!run.quiet) run.go.progress = [](const std::string& s) { std::cerr << "ste_gap: " << s << "\n"; };
  return ste::services::RunGap(std::move(run), std::cout, std::cerr);
}
