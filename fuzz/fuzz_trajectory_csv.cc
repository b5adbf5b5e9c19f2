// libFuzzer target: ReadTrajectoryCsvFromString on arbitrary bytes. The documented failure is
// io::DataError; the result must be internally consistent (all columns as long as time_s).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ste/io/trajectory_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ste::trajectory::RawTrajectory raw = ste::io::ReadTrajectoryCsvFromString(text, "fuzz.csv");
    const size_t n = raw.time_s.size();
    if (n == 0 || raw.altitude_m.size() != n || raw.line.size() != n) std::abort();
    for (size_t i = 1; i < n; ++i)
      if (!(raw.time_s[i] > raw.time_s[i - 1])) std::abort();  // strictly increasing, finite
  } catch (const ste::io::DataError&) {
  }
  return 0;
}
