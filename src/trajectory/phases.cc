#include "ste/trajectory/phases.h"

#include <algorithm>
#include <cmath>

namespace ste::trajectory {
namespace {

enum class Motion { kGround, kClimb, kLevel, kDescent };

double Median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

double At(const std::vector<double>& v, size_t i) { return i < v.size() ? v[i] : kMissing; }

// The rows with a time and an altitude, their smoothed altitude and vertical
// speed (rule 2), and their motion (rules 1 and 3).
struct Smoothed {
  std::vector<size_t> row;
  std::vector<double> t, h, vs;
  std::vector<Motion> motion;
};

Smoothed Smooth(const RawTrajectory& raw, const PhaseOptions& o) {
  Smoothed s;
  for (size_t i = 0; i < raw.time_s.size(); ++i)
    if (std::isfinite(raw.time_s[i]) && std::isfinite(At(raw.altitude_m, i))) s.row.push_back(i);
  const size_t n = s.row.size();
  s.t.resize(n);
  s.h.resize(n);
  s.vs.resize(n);
  s.motion.resize(n);
  for (size_t k = 0; k < n; ++k) s.t[k] = raw.time_s[s.row[k]];
  size_t lo = 0, hi = 0;
  std::vector<double> h_window, vr_window;
  for (size_t k = 0; k < n; ++k) {
    while (s.t[lo] < s.t[k] - o.smoothing_half_window_s) ++lo;
    while (hi + 1 < n && s.t[hi + 1] <= s.t[k] + o.smoothing_half_window_s) ++hi;
    hi = std::max(hi, k);  // the window holds the row itself, even for times out of order
    h_window.clear();
    vr_window.clear();
    for (size_t j = lo; j <= hi; ++j) {
      h_window.push_back(raw.altitude_m[s.row[j]]);
      const double vr = At(raw.vertical_rate_mps, s.row[j]);
      if (std::isfinite(vr)) vr_window.push_back(vr);
    }
    s.h[k] = Median(h_window);
    const double span = s.t[hi] - s.t[lo];
    s.vs[k] = !vr_window.empty() ? Median(vr_window)
              : span > 0         ? (raw.altitude_m[s.row[hi]] - raw.altitude_m[s.row[lo]]) / span
                                 : 0.0;
    const double gs = At(raw.groundspeed_mps, s.row[k]);
    s.motion[k] = gs < o.min_airborne_groundspeed_mps   ? Motion::kGround  // NaN: no reading, airborne
                  : s.vs[k] > o.level_vertical_speed_mps  ? Motion::kClimb
                  : s.vs[k] < -o.level_vertical_speed_mps ? Motion::kDescent
                                                          : Motion::kLevel;
  }
  return s;
}

// A run of one motion over smoothed rows [first, last].
struct Run {
  Motion motion;
  size_t first, last;
};

// Rule 4: runs shorter than the minimum join the run before them (the first
// the one after), and neighbours of one motion merge, until none is short.
std::vector<Run> MergedRuns(const Smoothed& s, const PhaseOptions& o) {
  std::vector<Run> runs;
  for (size_t k = 0; k < s.row.size(); ++k) {
    if (runs.empty() || runs.back().motion != s.motion[k]) runs.push_back({s.motion[k], k, k});
    else runs.back().last = k;
  }
  auto duration = [&s](const Run& r) { return s.t[r.last] - s.t[r.first]; };
  while (runs.size() > 1) {
    // The shortest run below the minimum goes first, so that a short spell
    // between two long runs of one motion reunites them.
    size_t shortest = runs.size();
    for (size_t r = 0; r < runs.size(); ++r)
      if (duration(runs[r]) < o.min_phase_duration_s && (shortest == runs.size() || duration(runs[r]) < duration(runs[shortest])))
        shortest = r;
    if (shortest == runs.size()) break;
    if (shortest == 0) runs[1].first = runs[0].first;
    else runs[shortest - 1].last = runs[shortest].last;
    runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(shortest));
    std::vector<Run> merged;
    for (const Run& r : runs) {
      if (!merged.empty() && merged.back().motion == r.motion) merged.back().last = r.last;
      else merged.push_back(r);
    }
    runs = std::move(merged);
  }
  return runs;
}

// 0 below the low band's top, 1 up to the high band's bottom, 2 above.
int Band(double h, const PhaseOptions& o) { return h < o.low_band_top_m ? 0 : h < o.high_band_bottom_m ? 1 : 2; }

FlightPhase ClimbPhase(int band) {
  return band == 0 ? FlightPhase::kInitialClimb : band == 1 ? FlightPhase::kClimb : FlightPhase::kClimbHigh;
}
FlightPhase DescentPhase(int band) {
  return band == 0 ? FlightPhase::kApproach : band == 1 ? FlightPhase::kDescentLow : FlightPhase::kDescent;
}

}  // namespace

const char* ToString(FlightPhase phase) {
  switch (phase) {
    case FlightPhase::kGround: return "ground";
    case FlightPhase::kInitialClimb: return "initial-climb";
    case FlightPhase::kClimb: return "climb";
    case FlightPhase::kClimbHigh: return "climb-high";
    case FlightPhase::kCruise: return "cruise";
    case FlightPhase::kLevel: return "level";
    case FlightPhase::kDescent: return "descent";
    case FlightPhase::kDescentLow: return "descent-low";
    case FlightPhase::kApproach: return "approach";
  }
  return "level";
}

bool FromString(const std::string& s, FlightPhase* phase) {
  for (FlightPhase p : {FlightPhase::kGround, FlightPhase::kInitialClimb, FlightPhase::kClimb,
                        FlightPhase::kClimbHigh, FlightPhase::kCruise, FlightPhase::kLevel, FlightPhase::kDescent,
                        FlightPhase::kDescentLow, FlightPhase::kApproach})
    if (s == ToString(p)) {
      *phase = p;
      return true;
    }
  return false;
}

std::vector<PhaseSegment> SegmentPhases(const RawTrajectory& raw, const PhaseOptions& o) {
  const Smoothed s = Smooth(raw, o);
  std::vector<PhaseSegment> out;
  if (s.row.size() < 2) return out;
  const std::vector<Run> runs = MergedRuns(s, o);
  // Rule 6: cruise is judged against the highest level flight of the whole flight.
  double top_level_m = -1e9;
  std::vector<double> level_median(runs.size(), 0.0);
  for (size_t r = 0; r < runs.size(); ++r) {
    if (runs[r].motion != Motion::kLevel) continue;
    level_median[r] = Median(std::vector<double>(s.h.begin() + static_cast<std::ptrdiff_t>(runs[r].first),
                                                 s.h.begin() + static_cast<std::ptrdiff_t>(runs[r].last) + 1));
    top_level_m = std::max(top_level_m, level_median[r]);
  }
  auto add = [&](FlightPhase phase, size_t first, size_t last) {
    PhaseSegment p;
    p.phase = phase;
    // Rows skipped between two segments go with the one after them; the last
    // segment runs to the end of the file.
    p.begin = out.empty() ? s.row[first] : out.back().end;
    p.end = last + 1 < s.row.size() ? s.row[last] + 1 : raw.time_s.size();
    p.start_s = s.t[first];
    p.end_s = s.t[last];
    p.altitude_start_m = s.h[first];
    p.altitude_end_m = s.h[last];
    out.push_back(p);
  };
  for (size_t r = 0; r < runs.size(); ++r) {
    const Run& run = runs[r];
    if (run.motion == Motion::kGround) {
      add(FlightPhase::kGround, run.first, run.last);
    } else if (run.motion == Motion::kLevel) {
      const bool cruise = level_median[r] >= o.cruise_altitude_fraction * top_level_m &&
                          s.t[run.last] - s.t[run.first] >= o.min_cruise_duration_s;
      add(cruise ? FlightPhase::kCruise : FlightPhase::kLevel, run.first, run.last);
    } else {
      // Rule 5: cut at the band edges; the band only moves on (a climb never
      // returns to a lower band within one run), so noise at an edge cannot
      // cut the run twice.
      const bool climb = run.motion == Motion::kClimb;
      size_t first = run.first;
      int band = Band(s.h[first], o);
      for (size_t k = run.first + 1; k <= run.last; ++k) {
        const int b = Band(s.h[k], o);
        if (climb ? b > band : b < band) {
          add(climb ? ClimbPhase(band) : DescentPhase(band), first, k - 1);
          first = k;
          band = b;
        }
      }
      add(climb ? ClimbPhase(band) : DescentPhase(band), first, run.last);
    }
  }
  return out;
}

}  // namespace ste::trajectory
