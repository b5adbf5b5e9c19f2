// Output of a fit: summary.json (keys in docs/outputs.md; JSON Schema in
// docs/schemas/summary.schema.json), the per-step CSV, and the short human
// summary printed by ste_fit. Flights are named by FlightNames (pipeline.h).
#pragma once

#include <string>

#include "ste/fit/pipeline.h"
#include "ste/fit/posterior.h"

namespace ste::fit {

struct RunInfo {
  std::string tool = "ste_fit";
  std::string version;
  std::string command_line;
  double total_seconds = 0;
  bool interrupted = false;  // stopped by SIGINT/SIGTERM: results are incomplete
};

// summary.json for one type's fit (2-space indented JSON text). `posterior`
// may be null (MAP only).
std::string SummaryJson(const FitRequest& req, const LoadResult& loaded, const TypeFit& fit, const RunInfo& run,
                        const Posterior* posterior = nullptr);

// Per-step table: one row per time step of every flight of the fit, SI units
// named in the header; `flight` is the flight's name, `timestamp` the step's
// time in ISO 8601 UTC beside `time_s`. Written atomically.
// @throw io::DataError on failure.
void WriteStepsCsv(const TypeFit& fit, const std::string& path);

// A few lines for a terminal.
std::string HumanSummary(const LoadResult& loaded, const TypeFit& fit, const Posterior* posterior = nullptr);

}  // namespace ste::fit
