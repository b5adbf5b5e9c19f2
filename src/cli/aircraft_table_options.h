// --aircraft FILE and --engines FILE, the same on every tool: a user's tables
// laid over the built-in ones (AircraftDatabase::WithFiles).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace ste::cli {

inline void AddAircraftTableOptions(CLI::App& app, std::string* aircraft_file, std::string* engines_file) {
  app.add_option("--aircraft", *aircraft_file, "Aircraft CSV with the columns of data/aircraft.csv: its types are "
                                               "added to the built-in ones, or replace those of the same typecode");
  app.add_option("--engines", *engines_file, "Engine CSV with the columns of data/engines.csv: added to the built-in "
                                             "engines, or replacing those of the same name");
}

}  // namespace ste::cli
