// ste_fit: drag polar (C_D0, e, k) and masses of an aircraft type from ADS-B
// climbs, with the stochastic total-energy model. Thin front end: read the
// options into a services::FitRun (cli::ParseFitCommandLine), run it, return
// its exit code (docs/reliability.md).
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include "ste/cli/fit_command_line.h"
#include "ste/services/fit_run.h"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> args(argv + 1, argv + argc);
  ste::cli::FitCommandLine parsed = ste::cli::ParseFitCommandLine(args);
  if (parsed.exit_code >= 0) {
    (parsed.exit_code == 0 ? std::cout : std::cerr) << parsed.message;
    return parsed.exit_code;
  }
  ste::services::FitRun& run = parsed.run;
  run.started = t0;
  run.command_line = argv[0];
  for (const std::string& a : args) run.command_line += " " + a;
  // From here on SIGINT/SIGTERM stop cleanly: sampling ends at the next
  // iteration, what exists is written and marked interrupted, exit 130.
  run.stop = &g_stop;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  return ste::services::RunFit(run, std::cout, std::cerr);
}
