#include "ste/trajectory/fuel_used.h"

#include <cmath>

namespace ste::trajectory {

std::vector<double> RecordedFuelUsed(const RawTrajectory& raw, double engines, double max_gap_s) {
  const std::vector<double>& ff = raw.fuel_flow_kg_s;
  if (ff.empty() || !(engines > 0) || ff.size() != raw.time_s.size()) return {};
  std::vector<double> used(ff.size(), kMissing);
  auto reading = [&](size_t i) { return std::isfinite(ff[i]) && ff[i] >= 0.0 && std::isfinite(raw.time_s[i]); };
  // The integral at the rows with a reading; a long gap breaks it for good.
  size_t prev = ff.size();  // last row with a reading
  bool broken = false;
  for (size_t i = 0; i < ff.size(); ++i) {
    if (!reading(i)) continue;
    if (prev == ff.size()) {
      used[i] = 0.0;
    } else {
      const double dt = raw.time_s[i] - raw.time_s[prev];
      if (!(dt <= max_gap_s)) broken = true;
      if (!broken) used[i] = used[prev] + engines * 0.5 * (ff[prev] + ff[i]) * dt;
    }
    prev = i;
  }
  // Rows between two readings: interpolated in time.
  std::vector<size_t> next(ff.size() + 1, ff.size());  // first row with a reading at or after i
  for (size_t i = ff.size(); i-- > 0;) next[i] = reading(i) ? i : next[i + 1];
  size_t left = ff.size();
  for (size_t i = 0; i < ff.size(); ++i) {
    if (reading(i)) {
      left = i;
      continue;
    }
    const size_t right = next[i];
    if (left == ff.size() || right == ff.size()) continue;
    const double w = (raw.time_s[i] - raw.time_s[left]) / (raw.time_s[right] - raw.time_s[left]);
    used[i] = (1.0 - w) * used[left] + w * used[right];  // NaN when either side is
  }
  return used;
}

}  // namespace ste::trajectory
