// Errors for bad input data: every message names file, line and column.
#pragma once

#include <new>
#include <stdexcept>
#include <string>
#include <system_error>

namespace ste::io {

// Process exit codes (sysexits.h values, as stan-dev/stan services use them).
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 64,     // bad command line
  kExitData = 65,      // input data malformed or unusable
  kExitNoInput = 66,   // input file missing or unreadable
  kExitSoftware = 70,  // internal error, or a fit that failed to converge
  kExitOsError = 71,   // the system refused a resource: a thread, memory (a resource limit)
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

// A failure of the system's resources rather than of the program: a thread the
// system refused (std::system_error from std::thread, Ceres's thread pool) or
// memory exhausted (std::bad_alloc). Returns what to tell the user, "" for any
// other error; the exit code is kExitOsError.
inline std::string ResourceFailure(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e))
    return "out of memory (a memory limit, ulimit -v?): fewer flights per run, --map-only or fewer --chains need less";
  if (const auto* se = dynamic_cast<const std::system_error*>(&e))
    if (se->code() == std::errc::resource_unavailable_try_again || se->code() == std::errc::not_enough_memory)
      return std::string("the system refused a thread (") + se->what() +
             "): a memory or process limit (ulimit -v, ulimit -u) leaves too little room for the threads of a fit";
  return "";
}

}  // namespace ste::io

