#include "ste/gap/where.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "ste/units.h"

namespace ste::gap {
namespace {

std::string Band(double value, double width, const char* unit) {
  const double lo = std::floor(value / width) * width;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f-%.0f %s", lo, lo + width, unit);
  return buf;
}

}  // namespace

std::vector<WhereEntry> WhereIsTheGap(const std::vector<StepMisfit>& misfits,
                                      const std::array<double, kNumChannels>& reference,
                                      const std::vector<std::string>& flight_names, const WhereOptions& o) {
  double ref_total = 0;
  for (double r : reference) ref_total += r;
  double total_excess = 0;
  for (const StepMisfit& s : misfits) total_excess += s.total() - ref_total;
  std::vector<WhereEntry> out;
  if (misfits.empty() || !(total_excess > 0)) return out;
  // dimension -> group label -> (steps, excess); the key keeps groups ordered.
  std::map<std::string, std::map<std::string, std::pair<int, double>>> groups;
  auto add = [&](const std::string& dim, const std::string& label, double excess) {
    auto& g = groups[dim][label];
    ++g.first;
    g.second += excess;
  };
  for (const StepMisfit& s : misfits) {
    const double excess = s.total() - ref_total;
    add("altitude", Band(s.altitude_m / units::kFoot_m, o.altitude_band_ft, "ft"), excess);
    add("phase", std::fabs(s.accel_mps2) > o.accel_threshold_mps2 ? "accelerating" : "constant speed", excess);
    add("manoeuvre", std::fabs(s.track_rate_radps) / units::kDeg_rad > o.turn_threshold_degps ? "turning" : "straight",
        excess);
    add("speed", Band(s.tas_mps / units::kKnot_mps, o.speed_band_kt, "kt TAS"), excess);
    const int bin = std::min(o.time_bins - 1, static_cast<int>(s.time_fraction * o.time_bins));
    char buf[48];
    std::snprintf(buf, sizeof buf, "%d-%d %% of the flight", 100 * bin / o.time_bins, 100 * (bin + 1) / o.time_bins);
    add("time", buf, excess);
    add("flight", s.flight < static_cast<int>(flight_names.size()) ? flight_names[s.flight] : std::to_string(s.flight),
        excess);
  }
  const double n = static_cast<double>(misfits.size());
  for (const auto& [dim, labels] : groups)
    for (const auto& [label, g] : labels) {
      if (!(g.second > 0)) continue;
      out.push_back({dim, label, g.first, g.first / n, g.second / total_excess, g.second / g.first});
    }
  // Channels: each channel's excess over its own reference.
  for (int c = 0; c < kNumChannels; ++c) {
    double e = 0;
    for (const StepMisfit& s : misfits) e += s.sq[c] - reference[c];
    if (e > 0) out.push_back({"channel", ChannelName(c), static_cast<int>(n), 1.0, e / total_excess, e / n});
  }
  std::stable_sort(out.begin(), out.end(), [](const WhereEntry& a, const WhereEntry& b) {
    // Concentration first: a group holding more of the excess than of the steps.
    const double ca = a.share - a.step_share, cb = b.share - b.step_share;
    return ca != cb ? ca > cb : a.share > b.share;
  });
  return out;
}

}  // namespace ste::gap
