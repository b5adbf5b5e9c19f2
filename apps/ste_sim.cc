// ste_sim: simulate ADS-B climbs of one aircraft type from a known drag polar.
//
//   ste_sim --type B744 --flights 10 --seed 7 --out sim/ [--effect wind=25 --effect bank=25 ...]
//
// Writes DIR/<TYPE>_sim<seed>_<i>.csv (the trajectory CSV input format), DIR/manifest.csv
// (file,typecode) and DIR/truth.json (every true value), all atomically. Same seed, same bytes.
// Exit codes: 0 ok, 64 bad options, 65 a bad --aircraft/--engines row, 66 such a file missing,
// 73 output not writable (or holding files ste_sim did not write, without --force), 78 unknown
// type or a configuration the aircraft cannot fly (e.g. too heavy to climb), 70 internal error.
#include <iostream>
#include <string>
#include <vector>

#include "ste/cli/sim_command_line.h"
#include "ste/services/sim_run.h"

int main(int argc, char** argv) {
  ste::cli::SimCommandLine parsed = ste::cli::ParseSimCommandLine(std::vector<std::string>(argv + 1, argv + argc));
  if (parsed.exit_code >= 0) {
    (parsed.exit_code == 0 ? std::cout : std::cerr) << parsed.message;
    return parsed.exit_code;
  }
  return ste::services::RunSim(parsed.run, std::cout, std::cerr);
}
