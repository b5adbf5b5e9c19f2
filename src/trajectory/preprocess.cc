// Climb-segment preprocessing: cleaning, segmentation, uniform grid, local fits.
#include "ste/trajectory/preprocess.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "ste/physics/atmosphere.h"
#include "ste/physics/constants.h"
#include "ste/trajectory/smoothing.h"
#include "ste/units.h"

namespace ste::trajectory {
namespace {

using io::DataError;
using units::kFoot_m;
using units::kKnot_mps;

// The physical domain of a transport aircraft in a climb. Rows outside it are dropped here, at
// the data boundary, so that the model never sees states it cannot fly (and never clamps).
// Altitude: below the Dead Sea with margin, up to the ceiling of the highest-flying type in the
// database (a Gulfstream G650 at 51,000 ft; no airliner is certified above 45,100 ft).
constexpr double kMinAltitude_ft = -1500.0;
constexpr double kMaxAltitude_ft = 51000.0;
constexpr double kMinAltitude_m = kMinAltitude_ft * kFoot_m;
constexpr double kMaxAltitude_m = kMaxAltitude_ft * kFoot_m;
// Airspeed: every type in the database lifts off above 90 kt, so 50 kt leaves room for a
// strong headwind on a groundspeed; 700 kt is Mach 1.1 at sea level, or a cruise groundspeed
// with a jet-stream tailwind.
constexpr double kMinAirspeed_kt = 50.0;
constexpr double kMaxAirspeed_kt = 700.0;
constexpr double kMinAirspeed_mps = kMinAirspeed_kt * kKnot_mps;
constexpr double kMaxAirspeed_mps = kMaxAirspeed_kt * kKnot_mps;
// Reported vertical rate: twice the best climb of any airliner, and beyond emergency descents.
constexpr double kMaxVerticalRate_fpm = 15000.0;
constexpr double kMaxVerticalRate_mps = kMaxVerticalRate_fpm * units::kFootPerMinute_mps;
// Static air temperature: the coldest tropical tropopause (about 183 K) and the hottest surface
// air recorded (about 330 K), each with 10 K of margin; outside, the reading is not Kelvin.
constexpr double kMinAirTemperature_K = 173.0;
constexpr double kMaxAirTemperature_K = 340.0;
// Roll angle: an airliner's flight envelope protection holds the bank within 67 deg and
// normal operations within 30 deg; a row beyond 60 deg is not part of a climb.
constexpr double kMaxRoll_deg = 60.0;
constexpr double kMaxRoll_rad = kMaxRoll_deg * units::kDeg_rad;
constexpr double kAltitudeSpike_m = 500.0 * kFoot_m;
constexpr double kMaxJumpRate_mps = 15000.0 * units::kFootPerMinute_mps;  // twice any airliner climb
constexpr double kJumpAllowance_m = 50.0 * kFoot_m;  // two 25 ft quantisation steps
// A position farther from the last than twice the speed allows, plus 2 km (a
// coarse or stale position fix), is a jump.
constexpr double kPositionJumpAllowance_m = 2000.0;
// More than this share of consecutive pairs jumping: several aircraft, not spikes.
constexpr double kInterleavedShare = 0.25;

// Haversine distance on a sphere of the mean Earth radius.
double GreatCircleDistance_m(double lat1_deg, double lon1_deg, double lat2_deg, double lon2_deg) {
  constexpr double kDeg = units::kDeg_rad, kEarthRadius_m = 6371008.8;  // IUGG mean radius
  const double dlat = (lat2_deg - lat1_deg) * kDeg, dlon = (lon2_deg - lon1_deg) * kDeg;
  const double a = std::sin(dlat / 2) * std::sin(dlat / 2) +
                   std::cos(lat1_deg * kDeg) * std::cos(lat2_deg * kDeg) * std::sin(dlon / 2) * std::sin(dlon / 2);
  return 2.0 * kEarthRadius_m * std::asin(std::min(1.0, std::sqrt(a)));
}
constexpr double kVrSpike_mps = 3000.0 * units::kFootPerMinute_mps;
constexpr double kSpeedSpike_mps = 30.0 * kKnot_mps;
// Epoch times near 1.6e9 s carry ~2e-7 s of rounding: sample/grid coincidence within 1 us.
constexpr double kTimeTol_s = 1e-6;
// Grid points over one climb segment: 10 million is 116 days at 1 s, far beyond any climb.
constexpr double kMaxGridPoints = 1e7;

double At(const std::vector<double>& v, size_t i) { return v.empty() ? std::nan("") : v[i]; }

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  double hi = v[m];
  if (v.size() % 2) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + m);
  return 0.5 * (lo + hi);
}

// Window of up to 2*half+1 rows around i, shifted inwards at the ends.
void Window(size_t i, size_t n, size_t half, size_t* lo, size_t* hi) {
  const size_t w = std::min(n, 2 * half + 1);
  size_t a = i >= half ? i - half : 0;
  if (a + w > n) a = n - w;
  *lo = a;
  *hi = a + w;  // exclusive
}

// Plain centred running median (truncated at the ends), skipping NaN.
std::vector<double> RunningMedian(const std::vector<double>& v, size_t half) {
  std::vector<double> out(v.size(), std::nan(""));
  std::vector<double> w;
  for (size_t i = 0; i < v.size(); ++i) {
    w.clear();
    const size_t lo = i >= half ? i - half : 0, hi = std::min(v.size(), i + half + 1);
    for (size_t k = lo; k < hi; ++k)
      if (std::isfinite(v[k])) w.push_back(v[k]);
    out[i] = Median(w);
  }
  return out;
}

// Deviation of each sample from a robust local line through its 7-row window: median of the
// values and times plus the median slope. A spike moves one value and two of six slopes,
// none of the medians; the trend term keeps end rows and sparse (10 s) climbs from
// looking like spikes.
std::vector<double> DetrendedDeviation(const std::vector<double>& t, const std::vector<double>& y) {
  const size_t n = t.size();
  std::vector<double> dev(n, 0.0);
  std::vector<double> wy, wt, ws;
  for (size_t i = 0; i < n; ++i) {
    size_t lo, hi;
    Window(i, n, 3, &lo, &hi);
    if (hi - lo < 3) continue;
    wy.clear(); wt.clear(); ws.clear();
    for (size_t k = lo; k < hi; ++k) {
      wy.push_back(y[k]);
      wt.push_back(t[k]);
      if (k + 1 < hi) ws.push_back((y[k + 1] - y[k]) / (t[k + 1] - t[k]));
    }
    const double pred = Median(wy) + Median(ws) * (t[i] - Median(wt));
    dev[i] = y[i] - pred;
  }
  return dev;
}

std::string Fmt(double v, int digits = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// "; dropped: 290 speed out of range (...), ..." for a message on why nothing was left.
std::string DropSummary(const std::map<std::string, int>& dropped) {
  std::string s;
  for (const auto& [reason, n] : dropped) s += (s.empty() ? "; dropped: " : ", ") + std::to_string(n) + " " + reason;
  return s;
}

std::string Utc(double epoch_s) {
  const long long s = static_cast<long long>(std::floor(epoch_s));
  const long long d = ((s % 86400) + 86400) % 86400;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld", d / 3600, (d / 60) % 60, d % 60);
  return buf;
}

// Linear interpolation of (t, y) at te; NaN outside or next to a NaN sample.
double Interp(const std::vector<double>& t, const std::vector<double>& y, double te) {
  if (y.empty() || t.empty() || te < t.front() - kTimeTol_s || te > t.back() + kTimeTol_s) return std::nan("");
  size_t j = std::upper_bound(t.begin(), t.end(), te) - t.begin();
  if (j == 0) return y[0];
  if (j >= t.size()) return std::abs(te - t.back()) < kTimeTol_s ? y.back() : std::nan("");
  const size_t i = j - 1;
  if (std::abs(te - t[i]) < kTimeTol_s) return y[i];
  const double w = (te - t[i]) / (t[j] - t[i]);
  return (1.0 - w) * y[i] + w * y[j];
}

// Longest run of true in mask: [*b, *e).
void LongestRun(const std::vector<bool>& mask, size_t* b, size_t* e) {
  *b = *e = 0;
  size_t i = 0;
  while (i < mask.size()) {
    if (!mask[i]) { ++i; continue; }
    size_t j = i;
    while (j < mask.size() && mask[j]) ++j;
    if (j - i > *e - *b) { *b = i; *e = j; }
    i = j;
  }
}

// Two aircraft interleaved in one file (without an icao24 column to tell them
// apart) make the altitude or the position jump back and forth between
// consecutive rows, in a large share of them; one aircraft's spikes are a few.
// Such a file is refused: no spike filter turns it into one climb.
void CheckOneAircraft(const RawTrajectory& raw, const std::vector<size_t>& idx, const std::vector<double>& t,
                      const std::vector<double>& h, const std::vector<double>& speed) {
  const bool positions = !raw.latitude_deg.empty() && !raw.longitude_deg.empty();
  size_t pairs = 0, jumps = 0, first = 0;
  for (size_t k = 1; k < idx.size(); ++k) {
    const double dt = t[k] - t[k - 1];
    ++pairs;
    bool jump = std::abs(h[k] - h[k - 1]) > kMaxJumpRate_mps * dt + kJumpAllowance_m;
    if (positions && !jump) {
      const double d = GreatCircleDistance_m(raw.latitude_deg[idx[k - 1]], raw.longitude_deg[idx[k - 1]],
                                             raw.latitude_deg[idx[k]], raw.longitude_deg[idx[k]]);
      const double fastest = std::max(speed[k], speed[k - 1]);
      jump = std::isfinite(d) && std::isfinite(fastest) && d > 2.0 * fastest * dt + kPositionJumpAllowance_m;
    }
    if (jump && jumps++ == 0) first = k;
  }
  if (pairs >= 20 && jumps > kInterleavedShare * pairs)
    throw DataError(raw.file, raw.line.empty() ? 0 : raw.line[idx[first]], 0,
                    "the " + std::string(positions ? "altitude or position" : "altitude") +
                        " jumps between consecutive rows in " + std::to_string(jumps) + " of " +
                        std::to_string(pairs) + " pairs (first here): this looks like two or more aircraft "
                        "interleaved in one file; give each aircraft its own file, or add an icao24 column");
}

}  // namespace

bool PreprocessOptions::Validate(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "PreprocessOptions: " + m;
    return false;
  };
  if (!(climb_floor_ft < climb_ceiling_ft))
    return fail("climb_floor_ft (" + Fmt(climb_floor_ft) + ") must be below climb_ceiling_ft (" +
                Fmt(climb_ceiling_ft) + ")");
  if (!std::isfinite(climb_floor_ft) || !std::isfinite(climb_ceiling_ft)) return fail("climb window must be finite");
  if (climb_index < 0) return fail("climb_index must be >= 0");
  if (!(grid_step_s >= 0.0) || !std::isfinite(grid_step_s)) return fail("grid_step_s must be >= 0 (0 = auto)");
  if (!(smoothing_window_s > 0.0) || !std::isfinite(smoothing_window_s))
    return fail("smoothing_window_s must be > 0");
  if (poly_order < 1 || poly_order > 3) return fail("poly_order must be 1, 2 or 3");
  if (!(max_gap_s > 0.0)) return fail("max_gap_s must be > 0");
  if (grid_step_s > 0.0 && max_gap_s < grid_step_s) return fail("max_gap_s must be >= grid_step_s");
  if (!(outlier_threshold >= 0.0) || !std::isfinite(outlier_threshold))
    return fail("outlier_threshold must be >= 0 (0 = no outlier removal)");
  if (min_grid_points < 2) return fail("min_grid_points must be >= 2");
  if (climb_floor_ft < kMinAltitude_ft || climb_ceiling_ft > kMaxAltitude_ft)
    return fail("the climb window must lie within [" + Fmt(kMinAltitude_ft) + ", " + Fmt(kMaxAltitude_ft) +
                "] ft, the altitudes a transport aircraft flies");
  if (!(lift_check_wing_area_m2 >= 0.0 && lift_check_min_mass_kg >= 0.0))
    return fail("lift_check_wing_area_m2 and lift_check_min_mass_kg must be >= 0 (0 = no lift check)");
  if (!(clean_check_max_mass_kg >= 0.0) || !std::isfinite(clean_check_max_mass_kg))
    return fail("clean_check_max_mass_kg must be >= 0 (0 = no clean-configuration check)");
  if (!(max_clean_lift_coefficient == 0.0 ||
        (max_clean_lift_coefficient >= kMinCleanLiftCoefficient && max_clean_lift_coefficient <= kMaxLiftCoefficient)))
    return fail("max_clean_lift_coefficient must be 0 (no clean-configuration check) or within [" +
                Fmt(kMinCleanLiftCoefficient, 1) + ", " + Fmt(kMaxLiftCoefficient, 1) + "]");
  return true;
}

namespace {

// TAS of every row from its CAS and pressure altitude: the ISA pressure there,
// and the ISA temperature offset by the file's temperature where a row has
// one (a missing temperature cell means ISA). NaN where CAS or altitude is.
std::vector<double> TasFromCasColumn(const RawTrajectory& raw) {
  std::vector<double> tas(raw.time_s.size(), NAN);
  for (size_t i = 0; i < tas.size(); ++i) {
    const double cas = raw.cas_mps[i], h = raw.altitude_m[i];
    if (!std::isfinite(cas) || !std::isfinite(h)) continue;
    double dT = 0.0;
    if (!raw.temperature_K.empty() && std::isfinite(raw.temperature_K[i]))
      dT = raw.temperature_K[i] - physics::IsaAtmosphere::Temperature(h, 0.0);
    tas[i] = physics::CasToTas<physics::IsaAtmosphere>(cas, h, dT);
  }
  return tas;
}

}  // namespace

FlightSeries Preprocess(const RawTrajectory& raw, const PreprocessOptions& opts) {
  std::string why;
  if (!opts.Validate(&why)) throw std::invalid_argument("Preprocess: " + why);
  FlightSeries out;
  out.file = raw.file;
  out.typecode = raw.typecode;
  out.icao24 = raw.icao24;
  out.callsign = raw.callsign;
  out.dropped = raw.dropped;
  out.warnings = raw.warnings;
  const size_t n_raw = raw.time_s.size();
  auto need = [&](const std::vector<double>& v, const char* name) {
    if (!v.empty() && v.size() != n_raw)
      throw std::invalid_argument(std::string("Preprocess: RawTrajectory::") + name + " has " +
                                  std::to_string(v.size()) + " rows, time_s has " + std::to_string(n_raw));
  };
  need(raw.altitude_m, "altitude_m");
  need(raw.groundspeed_mps, "groundspeed_mps");
  need(raw.tas_mps, "tas_mps");
  need(raw.cas_mps, "cas_mps");
  need(raw.vertical_rate_mps, "vertical_rate_mps");
  need(raw.track_rad, "track_rad");
  need(raw.temperature_K, "temperature_K");
  need(raw.roll_rad, "roll_rad");
  need(raw.mass_kg, "mass_kg");
  if (raw.altitude_m.size() != n_raw) throw std::invalid_argument("Preprocess: RawTrajectory has no altitude_m");

  // ---- airspeed source
  auto any_finite = [](const std::vector<double>& v) {
    return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  // Without a TAS column, a CAS (or IAS) column gives the true airspeed through
  // the ISA at the row's pressure altitude, with the file's temperature where
  // it has one: an air-relative speed, so no no-wind assumption is needed.
  const bool have_cas = !any_finite(raw.tas_mps) && any_finite(raw.cas_mps);
  const std::vector<double> tas_from_cas = have_cas ? TasFromCasColumn(raw) : std::vector<double>{};
  const std::vector<double>& tas_column = have_cas ? tas_from_cas : raw.tas_mps;
  const bool have_tas = any_finite(tas_column);
  const bool have_gs = any_finite(raw.groundspeed_mps);
  bool use_tas = have_tas && (opts.use_tas_column || !have_gs);
  if (have_tas && !opts.use_tas_column && !have_gs)
    out.warnings.push_back("use_tas_column is off but the file has no groundspeed values: " +
                           std::string(have_cas ? "TAS from CAS" : "TAS") + " used");
  if (!have_tas && !have_gs)
    throw DataError(raw.file, 0, 0,
                    "no airspeed: the " + std::string(raw.groundspeed_mps.empty() ? "TAS" : "groundspeed") +
                        " column has no values in " + std::to_string(n_raw) + " rows");
  const std::vector<double>& speed = use_tas ? tas_column : raw.groundspeed_mps;
  out.airspeed_source = !use_tas ? AirspeedSource::kGroundspeed : have_cas ? AirspeedSource::kCas : AirspeedSource::kTas;
  const std::vector<double>& vr = raw.vertical_rate_mps;

  // ---- 1. cleaning
  const std::string altitude_range =
      "altitude out of range [" + Fmt(kMinAltitude_ft) + " ft, " + Fmt(kMaxAltitude_ft) + " ft]";
  const std::string speed_range =
      "speed out of range (" + Fmt(kMinAirspeed_kt) + " kt, " + Fmt(kMaxAirspeed_kt) + " kt)";
  const std::string vr_range = "vertical rate out of range (+-" + Fmt(kMaxVerticalRate_fpm) + " ft/min)";
  const std::string temperature_range =
      "temperature out of range [" + Fmt(kMinAirTemperature_K) + " K, " + Fmt(kMaxAirTemperature_K) + " K]";
  const std::string roll_range = "roll beyond +-" + Fmt(kMaxRoll_deg) + " deg";
  std::vector<size_t> idx;
  idx.reserve(n_raw);
  for (size_t i = 0; i < n_raw; ++i) {
    const double t = raw.time_s[i], h = raw.altitude_m[i], v = speed[i];
    const double vr_i = At(vr, i), tau_i = At(raw.temperature_K, i);
    if (!std::isfinite(t)) { ++out.dropped["missing time"]; continue; }
    if (!std::isfinite(h)) { ++out.dropped["missing altitude"]; continue; }
    if (!std::isfinite(v)) { ++out.dropped["missing speed"]; continue; }
    if (h < kMinAltitude_m || h > kMaxAltitude_m) { ++out.dropped[altitude_range]; continue; }
    if (!(v > kMinAirspeed_mps && v < kMaxAirspeed_mps)) { ++out.dropped[speed_range]; continue; }
    if (std::abs(vr_i) > kMaxVerticalRate_mps) { ++out.dropped[vr_range]; continue; }  // NaN: no reading
    if (tau_i < kMinAirTemperature_K || tau_i > kMaxAirTemperature_K) { ++out.dropped[temperature_range]; continue; }
    if (std::abs(At(raw.roll_rad, i)) > kMaxRoll_rad) { ++out.dropped[roll_range]; continue; }  // NaN: no reading
    if (!idx.empty() && !(t > raw.time_s[idx.back()]))
      throw std::invalid_argument("Preprocess: time_s not strictly increasing at row " + std::to_string(i));
    idx.push_back(i);
  }
  if (idx.empty())
    throw DataError(raw.file, 0, 0,
                    "no usable climb segment: no row has time, altitude and speed in range" + DropSummary(out.dropped));

  std::vector<double> t, h, v;
  auto rebuild = [&]() {
    t.resize(idx.size()); v.resize(idx.size());
    for (size_t k = 0; k < idx.size(); ++k) { t[k] = raw.time_s[idx[k]]; v[k] = speed[idx[k]]; }
  };
  rebuild();
  h.resize(idx.size());
  for (size_t k = 0; k < idx.size(); ++k) h[k] = raw.altitude_m[idx[k]];

  // 25-ft feeds report some values 1 ft low (x24 instead of x25); undo it only when the file
  // is clearly quantised to 25 ft, so genuine 1-ft data are left alone.
  if (opts.fix_quantisation_artefact && h.size() >= 20) {
    size_t on_grid = 0, low = 0;
    for (double x : h) {
      const double ft = x / kFoot_m;
      const double r = ft - 25.0 * std::floor(ft / 25.0 + 1e-9);
      if (std::abs(r) < 1e-6 || std::abs(r - 25.0) < 1e-6) ++on_grid;
      else if (std::abs(r - 24.0) < 1e-6) ++low;
    }
    if (low > 0 && on_grid + low >= 0.9 * h.size() && low >= 0.02 * h.size()) {
      for (double& x : h) {
        const double ft = x / kFoot_m;
        const double r = ft - 25.0 * std::floor(ft / 25.0 + 1e-9);
        if (std::abs(r - 24.0) < 1e-6) x += kFoot_m;
      }
      out.assumptions.push_back("altitude: " + std::to_string(low) + " of " + std::to_string(h.size()) +
                                " values 1 ft below a multiple of 25 ft raised by 1 ft (rounding artefact of "
                                "25-ft-quantised feeds)");
    }
  }

  auto keep_if = [&](const std::vector<bool>& bad, const std::string& reason) {
    size_t w = 0;
    int n_bad = 0;
    for (size_t k = 0; k < idx.size(); ++k) {
      if (bad[k]) { ++n_bad; continue; }
      idx[w] = idx[k]; h[w] = h[k];
      ++w;
    }
    idx.resize(w); h.resize(w);
    if (n_bad) out.dropped[reason] += n_bad;
    rebuild();
  };

  CheckOneAircraft(raw, idx, t, h, v);
  const double s = opts.outlier_threshold;
  if (s > 0.0 && idx.size() >= 7) {
    {  // altitude spikes
      const auto dev = DetrendedDeviation(t, h);
      std::vector<bool> bad(idx.size());
      for (size_t k = 0; k < idx.size(); ++k) bad[k] = std::abs(dev[k]) > s * kAltitudeSpike_m;
      keep_if(bad, "altitude spike (> 500 ft off running median)");
    }
    for (int pass = 0; pass < 5 && idx.size() >= 7; ++pass) {  // jumps between consecutive rows
      const auto dev = DetrendedDeviation(t, h);
      std::vector<bool> bad(idx.size(), false);
      bool any = false;
      for (size_t k = 1; k < idx.size(); ++k) {
        const double dt = t[k] - t[k - 1];
        if (std::abs(h[k] - h[k - 1]) > s * (kMaxJumpRate_mps * dt + kJumpAllowance_m)) {
          bad[std::abs(dev[k]) >= std::abs(dev[k - 1]) ? k : k - 1] = true;
          any = true;
        }
      }
      if (!any) break;
      keep_if(bad, "altitude jump (implausible vertical speed)");
    }
    if (!vr.empty() && idx.size() >= 7) {  // vertical-rate spikes
      std::vector<double> r(idx.size());
      for (size_t k = 0; k < idx.size(); ++k) r[k] = vr[idx[k]];
      const auto med = RunningMedian(r, 3);
      std::vector<bool> bad(idx.size());
      for (size_t k = 0; k < idx.size(); ++k)
        bad[k] = std::isfinite(r[k]) && std::abs(r[k] - med[k]) > s * kVrSpike_mps;
      keep_if(bad, "vertical-rate spike (> 3000 ft/min off running median)");
    }
    if (idx.size() >= 7) {  // airspeed spikes
      const auto dev = DetrendedDeviation(t, v);
      std::vector<bool> bad(idx.size());
      for (size_t k = 0; k < idx.size(); ++k) bad[k] = std::abs(dev[k]) > s * kSpeedSpike_mps;
      keep_if(bad, std::string(use_tas ? "TAS" : "groundspeed") + " spike (> 30 kt off running median)");
    }
  }
  const size_t n = idx.size();

  // ---- 2. climb segmentation on a 5-row running median
  const double floor_m = opts.climb_floor_ft * kFoot_m, ceil_m = opts.climb_ceiling_ft * kFoot_m;
  const auto hmed = RunningMedian(h, 2);
  std::vector<std::pair<size_t, size_t>> climbs;
  long last_below = -1;
  for (size_t k = 0; k < n; ++k) {
    if (hmed[k] <= floor_m) last_below = static_cast<long>(k);
    else if (hmed[k] >= ceil_m && last_below >= 0) {
      climbs.emplace_back(static_cast<size_t>(last_below), k);
      last_below = -1;
    }
  }
  const std::string window = Fmt(opts.climb_floor_ft) + "-" + Fmt(opts.climb_ceiling_ft) + " ft";
  if (climbs.size() <= static_cast<size_t>(opts.climb_index)) {
    const double lo = *std::min_element(h.begin(), h.end()) / kFoot_m;
    const double hi = *std::max_element(h.begin(), h.end()) / kFoot_m;
    std::string msg = climbs.empty() ? "no climb through " + window
                                     : "climb " + std::to_string(opts.climb_index) + " through " + window +
                                           " requested, the file has " + std::to_string(climbs.size());
    msg += ": altitude range " + Fmt(lo) + "-" + Fmt(hi) + " ft";
    if (climbs.empty() && lo <= opts.climb_floor_ft && hi >= opts.climb_ceiling_ft)
      msg += " (the window is crossed, but not climbing)";
    // Metres labelled as feet stay below the window: say so when the vertical rate agrees.
    if (!vr.empty() && hi < opts.climb_ceiling_ft) {
      double dh = 0.0, dvr = 0.0;
      for (size_t k = 0; k + 1 < n; ++k) {
        const double a = vr[idx[k]], b = vr[idx[k + 1]], dt = t[k + 1] - t[k];
        if (!std::isfinite(a) || !std::isfinite(b) || dt > opts.max_gap_s) continue;
        dh += h[k + 1] - h[k];
        dvr += 0.5 * (a + b) * dt;
      }
      const double ratio = dh / dvr;
      if (std::abs(dvr) > 300.0 && ratio > 0.2 && ratio < 0.45)
        msg += "; the altitudes look like metres labelled as feet (altitude rate / vertical_rate = " +
               Fmt(ratio, 2) + ", 0.3048 expected for metres): check --unit altitude=m";
    }
    throw DataError(raw.file, 0, 0, msg + DropSummary(out.dropped));
  }
  const size_t seg_b = climbs[opts.climb_index].first, seg_e = climbs[opts.climb_index].second;
  out.assumptions.push_back("climb window " + window + ": segment from the last row at or below " +
                            Fmt(opts.climb_floor_ft) + " ft (line " + std::to_string(raw.line.empty() ? 0 : raw.line[idx[seg_b]]) +
                            ", " + Utc(t[seg_b]) + " UTC) to the first at or above " + Fmt(opts.climb_ceiling_ft) +
                            " ft (line " + std::to_string(raw.line.empty() ? 0 : raw.line[idx[seg_e]]) + ", " +
                            Utc(t[seg_e]) + " UTC), on a 5-row running median of altitude");
  if (climbs.size() > 1)
    out.warnings.push_back("the file has " + std::to_string(climbs.size()) + " climbs through " + window +
                           "; climb " + std::to_string(opts.climb_index) + " used");

  // ---- unit sanity (warnings only): altitude rate vs the reported vertical rate, speed level
  if (!vr.empty()) {
    double dh = 0.0, dvr = 0.0;
    for (size_t k = seg_b; k < seg_e; ++k) {
      const double a = vr[idx[k]], b = vr[idx[k + 1]], dt = t[k + 1] - t[k];
      if (!std::isfinite(a) || !std::isfinite(b) || dt > opts.max_gap_s) continue;
      dh += h[k + 1] - h[k];
      dvr += 0.5 * (a + b) * dt;
    }
    if (std::abs(dvr) > 300.0) {
      const double ratio = dh / dvr;
      if (ratio > 0.2 && ratio < 0.45)
        out.warnings.push_back("altitudes look like metres labelled as feet: altitude rate / vertical_rate = " +
                               Fmt(ratio, 2) + " (0.3048 expected for metres); check --unit altitude=m");
      else if (ratio < 0.7 || ratio > 1.4)
        out.warnings.push_back("altitude rate and vertical_rate column disagree (ratio " + Fmt(ratio, 2) +
                               "): check the units of both columns");
    }
  }
  {
    std::vector<double> seg_v(v.begin() + seg_b, v.begin() + seg_e + 1);
    const double med_kt = Median(seg_v) / kKnot_mps;
    if (med_kt < 80.0 || med_kt > 450.0)
      out.warnings.push_back("airspeeds look absurd for a climb through " + window + " (median " + Fmt(med_kt) +
                             " kt): check the speed unit");
  }

  // ---- 3. uniform grid over the segment
  std::vector<double> seg_dt;
  for (size_t k = seg_b; k < seg_e; ++k) seg_dt.push_back(t[k + 1] - t[k]);
  const double median_dt = Median(seg_dt);
  const double dt = opts.grid_step_s > 0.0 ? opts.grid_step_s : std::max(1.0, std::round(median_dt));
  const double t_b = t[seg_b], t_e = t[seg_e];
  // A timestamp jump inside the segment (years, or garbage epochs) would ask for billions of
  // grid points (15 GB for 1e9 s at 1 s): refuse before allocating, and before the cast.
  const double n_grid_d = std::floor((t_e - t_b + kTimeTol_s) / dt) + 1.0;
  if (!(n_grid_d <= kMaxGridPoints))
    throw DataError(raw.file, raw.line.empty() ? 0 : raw.line[idx[seg_e]], 0,
                    "climb segment spans " + Fmt(t_e - t_b) + " s (" + Fmt(n_grid_d) + " grid points of " +
                        Fmt(dt) + " s, limit " + Fmt(kMaxGridPoints) +
                        "): timestamps jump; is the file one flight with sorted times?");
  const size_t n_grid = static_cast<size_t>(n_grid_d);
  std::vector<double> grid(n_grid);
  for (size_t g = 0; g < n_grid; ++g) grid[g] = t_b + g * dt;
  // Gap runs: rows split where consecutive samples are more than max_gap_s apart.
  std::vector<size_t> run_of(n, 0);
  for (size_t k = 1; k < n; ++k) run_of[k] = run_of[k - 1] + (t[k] - t[k - 1] > opts.max_gap_s ? 1 : 0);
  std::vector<bool> valid(n_grid, true);
  std::vector<size_t> grid_run(n_grid, 0);
  size_t n_gap_points = 0;
  for (size_t g = 0; g < n_grid; ++g) {
    size_t j = std::upper_bound(t.begin(), t.end(), grid[g] + kTimeTol_s) - t.begin();  // first row after
    const size_t i = j == 0 ? 0 : j - 1;                                           // last row at/before
    grid_run[g] = run_of[i];
    if (std::abs(grid[g] - t[i]) < kTimeTol_s) continue;  // on a sample
    if (j >= n || t[j] - t[i] > opts.max_gap_s) { valid[g] = false; ++n_gap_points; }
  }
  // A valid stretch never spans a gap, but guard the run change explicitly.
  for (size_t g = 1; g < n_grid; ++g)
    if (valid[g] && valid[g - 1] && grid_run[g] != grid_run[g - 1]) valid[g] = false;
  size_t gb, ge;
  LongestRun(valid, &gb, &ge);
  if (n_gap_points > 0) {
    const std::string reason = "grid points in gaps > " + Fmt(opts.max_gap_s) + " s";
    out.dropped[reason] += static_cast<int>(n_gap_points);
    const size_t outside = n_grid - (ge - gb) - n_gap_points;
    if (outside) out.dropped["grid points outside the longest gap-free piece"] += static_cast<int>(outside);
    out.warnings.push_back("segment cut at gaps longer than " + Fmt(opts.max_gap_s) + " s: kept " +
                           std::to_string(ge - gb) + " of " + std::to_string(n_grid) + " grid points (" +
                           Utc(ge > gb ? grid[gb] : t_b) + "-" + Utc(ge > gb ? grid[ge - 1] : t_e) + " UTC)");
  }
  if (ge - gb < static_cast<size_t>(opts.min_grid_points))
    throw DataError(raw.file, 0, 0,
                    "no usable climb segment: " + std::to_string(ge - gb) + " grid points (minimum " +
                        std::to_string(opts.min_grid_points) + ") after cutting at gaps > " + Fmt(opts.max_gap_s) +
                        " s" +
                        // Epoch milliseconds read as seconds make every interval 1000 s.
                        (median_dt > opts.max_gap_s && std::abs(median_dt / 1000.0 - std::round(median_dt / 1000.0)) < 0.05
                             ? "; median sampling interval " + Fmt(median_dt) + " s: milliseconds? (--unit timestamp=ms)"
                             : std::string()));
  const size_t run = grid_run[gb];
  // Samples of this gap-free run feed the fits, including those just outside the segment.
  size_t rb = 0;
  while (run_of[rb] != run) ++rb;
  size_t re = rb;
  while (re < n && run_of[re] == run) ++re;
  const double t_ref = grid[gb];
  std::vector<double> rt, rh, rv, rtrk;
  for (size_t k = rb; k < re; ++k) {
    rt.push_back(t[k] - t_ref);
    rh.push_back(h[k]);
    rv.push_back(v[k]);
    rtrk.push_back(At(raw.track_rad, idx[k]));
  }
  std::vector<double> te;
  for (size_t g = gb; g < ge; ++g) te.push_back(grid[g] - t_ref);

  // ---- 4. local polynomial fits
  LocalFitOptions fo;
  fo.order = opts.poly_order;
  // Sparse data: keep poly_order + 2 sampling intervals in the window.
  fo.window_s = std::max(opts.smoothing_window_s, (opts.poly_order + 2) * median_dt);
  fo.max_window_s = 3.0 * fo.window_s;
  const auto fh = LocalPolynomialFit(rt, rh, te, fo);
  const auto fv = LocalPolynomialFit(rt, rv, te, fo);
  const bool have_track = any_finite(rtrk);
  std::vector<LocalFit> ftrk;
  if (have_track) ftrk = LocalPolynomialFit(rt, UnwrapAngles(rtrk), te, fo);
  // The along-track wind W = groundspeed - TAS at the raw samples that have both
  // (cos gamma > 0.99 in a climb: the horizontal TAS is TAS to within 1 %), fitted
  // like the states; its rate is the wind-shear part of the inertial acceleration.
  std::vector<LocalFit> fw;
  if (use_tas && opts.wind_shear_from_groundspeed && any_finite(raw.groundspeed_mps)) {
    std::vector<double> wt, wv;
    for (size_t k = rb; k < re; ++k) {
      const double gs = At(raw.groundspeed_mps, idx[k]);
      if (std::isfinite(gs) && std::isfinite(v[k])) wt.push_back(t[k] - t_ref), wv.push_back(gs - v[k]);
    }
    if (wt.size() >= static_cast<size_t>(opts.poly_order + 2)) fw = LocalPolynomialFit(wt, wv, te, fo);
  }

  const size_t m = te.size();
  std::vector<double> alt(m), vs(m), tas(m), acc(m), gam(m), trate(m);
  std::vector<bool> ok(m, true);
  size_t n_nofit = 0, n_steep = 0, n_lift = 0, n_flaps = 0;
  const bool clean_check = opts.lift_check_wing_area_m2 > 0.0 && opts.clean_check_max_mass_kg > 0.0 &&
                           opts.max_clean_lift_coefficient > 0.0;
  for (size_t g = 0; g < m; ++g) {
    if (fh[g].n == 0 || fv[g].n == 0) { ok[g] = false; ++n_nofit; continue; }
    alt[g] = fh[g].value;
    vs[g] = fh[g].d1;
    if (use_tas) {
      tas[g] = fv[g].value;
      acc[g] = fv[g].d1;
    } else {  // path speed with no wind; d/dt by the chain rule
      const double gs = fv[g].value;
      tas[g] = std::sqrt(gs * gs + vs[g] * vs[g]);
      acc[g] = (gs * fv[g].d1 + vs[g] * fh[g].d2) / tas[g];
    }
    if (!(tas[g] > std::abs(vs[g]))) { ok[g] = false; ++n_steep; continue; }
    gam[g] = std::asin(vs[g] / tas[g]);
    if (opts.lift_check_wing_area_m2 > 0.0) {
      // C_L per kilogram of mass; ISA density: a real day's differs by a few percent, far
      // inside both thresholds' margins.
      const double q_Pa = 0.5 * physics::IsaAtmosphere::Density(alt[g], 0.0) * tas[g] * tas[g];
      const double cl_per_kg = physics::kG0_mps2 * std::cos(gam[g]) / (q_Pa * opts.lift_check_wing_area_m2);
      if (opts.lift_check_min_mass_kg > 0.0 && !(opts.lift_check_min_mass_kg * cl_per_kg <= kMaxLiftCoefficient)) {
        ok[g] = false, ++n_lift;
        continue;
      }
      if (clean_check && !(opts.clean_check_max_mass_kg * cl_per_kg <= opts.max_clean_lift_coefficient)) {
        ok[g] = false, ++n_flaps;
        continue;
      }
    }
    trate[g] = have_track && ftrk[g].n > 0 ? ftrk[g].d1 : std::nan("");
  }
  if (n_nofit) out.dropped["grid points without enough samples for the fit"] += static_cast<int>(n_nofit);
  if (n_steep) out.dropped["grid points with |vs| >= airspeed"] += static_cast<int>(n_steep);
  if (n_lift)
    out.dropped["grid points needing a lift coefficient above " + Fmt(kMaxLiftCoefficient) + " at OEW"] +=
        static_cast<int>(n_lift);
  if (n_flaps)
    out.dropped["grid points flown with flaps or slats out (C_L above " + Fmt(opts.max_clean_lift_coefficient, 2) +
                " at MTOW)"] += static_cast<int>(n_flaps);
  size_t ob, oe;
  LongestRun(ok, &ob, &oe);
  if (oe - ob < m) {
    const size_t outside = m - (oe - ob) - n_nofit - n_steep - n_lift - n_flaps;
    if (outside) out.dropped["grid points outside the longest gap-free piece"] += static_cast<int>(outside);
  }
  if (oe - ob < static_cast<size_t>(opts.min_grid_points))
    throw DataError(raw.file, 0, 0,
                    "no usable climb segment: " + std::to_string(oe - ob) + " usable grid points (minimum " +
                        std::to_string(opts.min_grid_points) + ")" + DropSummary(out.dropped) +
                        (n_lift ? "; the airspeeds are too low for the aircraft's weight: check the speed unit"
                         : n_flaps ? "; the climb is flown below the minimum clean speed (--max-clean-cl 0 keeps "
                                     "those points)"
                                   : std::string()));

  // ---- 5. outputs and observations
  const double t0 = t_ref + te[ob];
  out.t0_epoch_s = t0;
  out.dt_s = dt;
  std::vector<double> abs_t(rt.size());
  for (size_t k = 0; k < rt.size(); ++k) abs_t[k] = rt[k] + t_ref - t0;
  auto obs = [&](const std::vector<double>& col) {
    std::vector<double> y(re - rb);
    for (size_t k = rb; k < re; ++k) y[k - rb] = At(col, idx[k]);
    std::vector<double> r;
    for (size_t g = ob; g < oe; ++g) r.push_back(Interp(abs_t, y, te[g] + t_ref - t0));
    return r;
  };
  for (size_t g = ob; g < oe; ++g) {
    out.time_s.push_back(te[g] + t_ref - t0);
    out.altitude_m.push_back(alt[g]);
    out.tas_mps.push_back(tas[g]);
    out.accel_mps2.push_back(acc[g]);
    out.vs_mps.push_back(vs[g]);
    out.gamma_rad.push_back(gam[g]);
    if (have_track) out.track_rate_radps.push_back(trate[g]);
    if (!fw.empty()) out.wind_accel_mps2.push_back(fw[g].n > 0 ? fw[g].d1 : 0.0);
  }
  {
    std::vector<double> y(rh.begin(), rh.end());  // cleaned (artefact-corrected) altitudes
    for (size_t g = ob; g < oe; ++g) out.altitude_obs_m.push_back(Interp(abs_t, y, te[g] + t_ref - t0));
  }
  out.groundspeed_obs_mps = obs(raw.groundspeed_mps);  // NaN throughout if the file has none
  if (!vr.empty()) out.vs_obs_mps = obs(vr);
  if (!raw.temperature_K.empty()) out.temperature_obs_K = obs(raw.temperature_K);
  if (!raw.mass_kg.empty()) out.mass_obs_kg = obs(raw.mass_kg);
  int roll_missing = 0;
  if (!raw.roll_rad.empty()) {
    out.load_factor = obs(raw.roll_rad);
    for (double& n : out.load_factor) {
      if (!std::isfinite(n)) ++roll_missing;
      n = std::isfinite(n) ? 1.0 / std::cos(n) : 1.0;
    }
  }
  if (use_tas) {
    out.tas_obs_mps = obs(tas_column);
  } else {  // the observed counterpart of the path speed
    out.tas_obs_mps.resize(out.size());
    for (size_t g = 0; g < out.size(); ++g) {
      const double gs = out.groundspeed_obs_mps[g];
      const double w = !out.vs_obs_mps.empty() && std::isfinite(out.vs_obs_mps[g]) ? out.vs_obs_mps[g] : out.vs_mps[g];
      out.tas_obs_mps[g] = std::sqrt(gs * gs + w * w);
    }
  }

  out.assumptions.push_back("uniform grid: dt = " + Fmt(dt, dt == std::round(dt) ? 0 : 3) + " s" +
                            (opts.grid_step_s > 0.0 ? "" : " (median sampling interval " + Fmt(median_dt, 1) + " s)") +
                            ", " + std::to_string(out.size()) + " points from " + Utc(t0) + " UTC");
  if (clean_check)
    out.assumptions.push_back("clean configuration: grid points with C_L above " +
                              Fmt(opts.max_clean_lift_coefficient, 2) + " at MTOW (" +
                              Fmt(opts.clean_check_max_mass_kg, 0) + " kg) left out: " + std::to_string(n_flaps) +
                              " of " + std::to_string(m));
  out.assumptions.push_back("smoothing: local polynomial of order " + std::to_string(opts.poly_order) +
                            " fitted by least squares to the raw samples within " + Fmt(fo.window_s, 0) +
                            " s around each grid point");
  if (use_tas && have_cas)
    out.assumptions.push_back(std::string("airspeed: TAS from the CAS column through the ISA at the pressure altitude, ") +
                              (raw.temperature_K.empty() ? "ISA temperature" : "the file's temperature"));
  else if (use_tas)
    out.assumptions.push_back("airspeed: TAS column");
  if (!out.temperature_obs_K.empty())
    out.assumptions.push_back("temperature: the file's static air temperature sets the air and turns the "
                              "pressure-altitude rate into the geometric climb rate (times T / T_ISA)");
  if (!out.load_factor.empty())
    out.assumptions.push_back("roll: the lift carries the load factor 1 / cos(roll) of the roll column" +
                              (roll_missing > 0 ? "; wings level at the " + std::to_string(roll_missing) +
                                                      " grid points without a roll reading"
                                                : std::string()));
  if (!out.wind_accel_mps2.empty())
    out.assumptions.push_back("wind shear: the along-track wind's rate d(groundspeed - TAS)/dt is part of the "
                              "acceleration in the energy balance");
  else if (use_tas)
    out.assumptions.push_back("wind shear: none (no groundspeed beside the airspeed); acceleration dTAS/dt");
  else
    out.assumptions.push_back("no wind: airspeed taken as sqrt(groundspeed^2 + vertical_speed^2)");
  return out;
}

}  // namespace ste::trajectory
