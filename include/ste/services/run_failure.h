// Where a tool's run stopped when it failed, for a program that reports
// failures its own way (the Python package's exceptions) rather than by the
// message on the error stream and the exit code.
#pragma once

#include <string>

#include "ste/io/errors.h"

namespace ste::services {

struct RunFailure {
  io::ErrorKind kind = io::ErrorKind::kNone;
  std::string file;          // the file the error names ("" none)
  int line = 0, column = 0;  // 1-based; 0: not applicable
  std::string message;       // the message, as the tool prints it after "<tool>: "
};

}  // namespace ste::services
