// The --version flag and the command-line parse every tool shares: the same
// text for --version and the same exit codes for --help and bad options.
#pragma once

#include <CLI/CLI.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "ste/services/exit_codes.h"
#include "ste/build_info.h"
#include "ste/io/errors.h"

namespace ste::cli {

// --version prints VersionText(tool): the version, commit and build options.
inline void AddVersionFlag(CLI::App& app, const std::string& tool) {
  app.set_version_flag("--version", [tool] {
    std::string v = ste::VersionText(tool);
    return v.substr(0, v.size() - 1);  // CLI11 adds the final newline
  }, "Print the version, commit and build options, and exit");
}

// Parses the command line. Returns -1 when the run goes on, else the exit
// code: 0 after --help or --version, services::kExitUsage for a bad option (CLI11
// has printed why).
inline int ParseOrExitCode(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : services::kExitUsage;
  }
  return -1;
}

// The same from a list of arguments (without the program's name), with what
// CLI11 prints (the help, the version, why an option is bad) put in *message
// rather than on the terminal.
inline int ParseOrExitCode(CLI::App& app, const std::vector<std::string>& args, std::string* message) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    std::ostringstream out, err;
    const int code = app.exit(e, out, err) == 0 ? 0 : services::kExitUsage;
    *message = out.str() + err.str();
    return code;
  }
  return -1;
}

}  // namespace ste::cli
