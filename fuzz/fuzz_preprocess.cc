// libFuzzer target: parse, then segment the flight into its phases (which ste_fit does for every
// file, to say which phases it holds), then Preprocess. Only io::DataError and std::invalid_argument
// are documented; any other exception escapes and libFuzzer reports it as a crash.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "ste/io/trajectory_csv.h"
#include "ste/trajectory/phases.h"
#include "ste/trajectory/preprocess.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 16) return 0;  // long inputs only slow the search down
  const std::string text(reinterpret_cast<const char*>(data), size);
  ste::trajectory::PreprocessOptions opts;
  opts.climb_floor_ft = 1000;  // a low window so that small inputs reach the later stages
  opts.climb_ceiling_ft = 2000;
  opts.min_grid_points = 3;
  try {
    const auto raw = ste::io::ReadTrajectoryCsvFromString(text, "fuzz.csv");
    // Phases are runs of rows in time order that do not overlap.
    size_t last_end = 0;
    for (const auto& p : ste::trajectory::SegmentPhases(raw)) {
      if (p.begin >= p.end || p.end > raw.time_s.size() || p.begin < last_end || !(p.start_s <= p.end_s))
        std::abort();
      last_end = p.end;
    }
    const auto s = ste::trajectory::Preprocess(raw, opts);
    const size_t n = s.size();
    if (n < 3 || s.altitude_m.size() != n || s.tas_mps.size() != n || s.vs_mps.size() != n ||
        s.gamma_rad.size() != n || s.accel_mps2.size() != n || s.tas_obs_mps.size() != n)
      std::abort();
    for (size_t i = 0; i < n; ++i)
      if (!std::isfinite(s.altitude_m[i]) || !std::isfinite(s.tas_mps[i]) || !std::isfinite(s.gamma_rad[i]))
        std::abort();  // the fit assumes finite smoothed states
  } catch (const ste::io::DataError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
