// Errors for bad input data: every message names file, line and column.
#pragma once

#include <stdexcept>
#include <string>

namespace ste::io {

// Process exit codes (sysexits.h values, as stan-dev/stan services use them).
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 64,     // bad command line
  kExitData = 65,      // input data malformed or unusable
  kExitNoInput = 66,   // input file missing or unreadable
  kExitSoftware = 70,  // internal error, or a fit that failed to converge
  kExitCantCreate = 73,  // output could not be written
  kExitConfig = 78,    // bad configuration (unknown type, invalid option values)
  kExitInterrupted = 130,  // stopped by SIGINT/SIGTERM
};

// A problem with input data. line/column are 1-based; 0 means "not applicable".
class DataError : public std::runtime_error {
 public:
  DataError(std::string file, int line, int column, const std::string& what, int exit_code = kExitData)
      : std::runtime_error(Format(file, line, column, what)),
        file_(std::move(file)), line_(line), column_(column), exit_code_(exit_code) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  int exit_code() const { return exit_code_; }

  static std::string Format(const std::string& file, int line, int column, const std::string& what) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
    return s + ": " + what;
  }

 private:
  std::string file_;
  int line_, column_;
  int exit_code_;
};

}  // namespace ste::io
