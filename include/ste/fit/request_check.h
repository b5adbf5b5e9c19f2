// The option values of a fit request checked with the names the tools give
// them on the command line, so that an error names what the user typed:
// "--climb-floor 12000: must be below --climb-ceiling 10000" rather than the
// library's field names. Covers the options ste_fit, ste_gap and
// ste_logdensity expose; the options' own Validate() still runs afterwards for
// everything else.
//
//   if (std::string bad = fit::CheckRequestValues(req); !bad.empty()) return Fail(kExitConfig, bad);
#pragma once

#include <string>

#include "ste/fit/pipeline.h"

namespace ste::fit {

// The first problem found, as "--option value: requirement"; "" when fine.
std::string CheckRequestValues(const FitRequest& req);

}  // namespace ste::fit
