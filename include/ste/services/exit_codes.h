// The tools' process exit codes (sysexits.h values, as stan-dev/stan's
// services use them) and how the library's error kinds map to them. The
// library below this layer only classifies failures (io::ErrorKind); the codes
// are a property of the command-line tools, documented in docs/reliability.md.
#pragma once

#include "ste/io/errors.h"

namespace ste::services {

enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 64,         // bad command line
  kExitData = 65,          // input data malformed or unusable
  kExitNoInput = 66,       // input file missing or unreadable
  kExitSoftware = 70,      // internal error, or a fit that failed to converge
  kExitOsError = 71,       // the system refused a resource: a thread, memory (a resource limit)
  kExitCantCreate = 73,    // output could not be written
  kExitConfig = 78,        // bad configuration (unknown type, invalid option values)
  kExitInterrupted = 130,  // stopped by SIGINT/SIGTERM
};

// The exit code of a failure of `kind`; 0 for ErrorKind::kNone.
inline int ExitCodeFor(io::ErrorKind kind) {
  switch (kind) {
    case io::ErrorKind::kNone: return kExitOk;
    case io::ErrorKind::kUsage: return kExitUsage;
    case io::ErrorKind::kData: return kExitData;
    case io::ErrorKind::kNoInput: return kExitNoInput;
    case io::ErrorKind::kCantCreate: return kExitCantCreate;
    case io::ErrorKind::kConfig: return kExitConfig;
    case io::ErrorKind::kResource: return kExitOsError;
    case io::ErrorKind::kInternal: return kExitSoftware;
  }
  return kExitSoftware;
}

// The exit code of a DataError.
inline int ExitCodeFor(const io::DataError& e) { return ExitCodeFor(e.kind()); }

}  // namespace ste::services
