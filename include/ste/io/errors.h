// Errors for bad input data: every message names file, line and column.
#pragma once

#include <new>
#include <stdexcept>
#include <string>
#include <system_error>

namespace ste::io {

// What kind of failure an error is. The library classifies; the process exit
// code each kind maps to is the tools' business (services::ExitCodeFor), so
// that a program linking the library can report failures its own way.
enum class ErrorKind {
  kNone,        // no failure
  kUsage,       // the request itself is wrong (a missing choice the data do not make)
  kData,        // input data malformed or unusable
  kNoInput,     // an input file missing or unreadable
  kCantCreate,  // an output could not be written
  kConfig,      // bad configuration (unknown type, invalid option values)
  kResource,    // the system refused a resource: a thread, memory
  kInternal,    // an internal error, or a fit that failed to converge
};

// The kind's name as written in summary.json ("data", "no_input", ...).
inline const char* ErrorKindName(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kNone: return "none";
    case ErrorKind::kUsage: return "usage";
    case ErrorKind::kData: return "data";
    case ErrorKind::kNoInput: return "no_input";
    case ErrorKind::kCantCreate: return "cant_create";
    case ErrorKind::kConfig: return "config";
    case ErrorKind::kResource: return "resource";
    case ErrorKind::kInternal: return "internal";
  }
  return "internal";
}

// A problem with input data. line/column are 1-based; 0 means "not applicable".
class DataError : public std::runtime_error {
 public:
  DataError(std::string file, int line, int column, const std::string& what, ErrorKind kind = ErrorKind::kData)
      : std::runtime_error(Format(file, line, column, what)),
        file_(std::move(file)), line_(line), column_(column), kind_(kind) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  ErrorKind kind() const { return kind_; }

  static std::string Format(const std::string& file, int line, int column, const std::string& what) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
    return s + ": " + what;
  }

 private:
  std::string file_;
  int line_, column_;
  ErrorKind kind_;
};

// A failure of the system's resources rather than of the program: a thread the
// system refused (std::system_error from std::thread, Ceres's thread pool) or
// memory exhausted (std::bad_alloc). Returns what to tell the user, "" for any
// other error; its kind is ErrorKind::kResource.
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

