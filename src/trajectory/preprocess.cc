// Climb-segment preprocessing: cleaning, segmentation, uniform grid, local fits.
#include "ste/trajectory/preprocess.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "ste/physics/atmosphere.h"
#include "ste/physics/constants.h"
#include "ste/trajectory/fuel_used.h"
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

constexpr char kOutsidePiece[] = "grid points outside the longest gap-free piece";

std::string Fmt(double v, int digits = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// "; dropped: 290 speed out of range (...), ..." for a message on why nothing was left.
std::string DropSummary(const DropCounts& dropped) {
  std::string s;
  for (const auto& [reason, e] : dropped)
    s += (s.empty() ? "; dropped: " : ", ") + std::to_string(e.count) + " " + reason;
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
  if (has_time_segment() && !(segment_start_s < segment_end_s))
    return fail("segment_start_s must be below segment_end_s (both finite)");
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
  if (!(fuel_flow_engines >= 0.0 && fuel_flow_engines <= 8.0))
    return fail("fuel_flow_engines must be within [0, 8] (0 = the fuel-flow column is not used)");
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

namespace {

// One flight's preprocessing, as its stages: the columns checked, the airspeed
// chosen, the rows cleaned (ranges, the 25-ft artefact, outliers), the climb
// segment found and its units checked, the uniform grid laid over its longest
// gap-free piece, the states fitted on it, and the outputs with their
// observations and assumptions. Each stage reads what the earlier ones left in
// the members; what it drops is counted in out_.dropped, what it assumes goes
// to out_.assumptions.
class Preprocessor {
 public:
  Preprocessor(const RawTrajectory& raw, const PreprocessOptions& opts)
      : raw_(raw), opts_(opts), n_raw_(raw.time_s.size()), vr_(raw.vertical_rate_mps) {}

  FlightSeries Run() {
    CheckColumns();
    ChooseAirspeed();
    KeepRowsInRange();
    FixQuantisationArtefact();
    CheckOneAircraft(raw_, idx_, t_, h_, v_);
    RemoveOutliers();
    FindClimbSegment();
    CheckUnits();
    LayGrid();
    FitStates();
    WriteOutputs();
    DescribeAssumptions();
    return std::move(out_);
  }

 private:
  static bool AnyFinite(const std::vector<double>& v) {
    return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  }

  void CheckColumns() {
    out_.file = raw_.file;
    out_.typecode = raw_.typecode;
    out_.icao24 = raw_.icao24;
    out_.callsign = raw_.callsign;
    out_.dropped = raw_.dropped;
    out_.warnings = raw_.warnings;
    auto need = [&](const std::vector<double>& v, const char* name) {
      if (!v.empty() && v.size() != n_raw_)
        throw std::invalid_argument(std::string("Preprocess: RawTrajectory::") + name + " has " +
                                    std::to_string(v.size()) + " rows, time_s has " + std::to_string(n_raw_));
    };
    need(raw_.altitude_m, "altitude_m");
    need(raw_.groundspeed_mps, "groundspeed_mps");
    need(raw_.tas_mps, "tas_mps");
    need(raw_.cas_mps, "cas_mps");
    need(raw_.vertical_rate_mps, "vertical_rate_mps");
    need(raw_.track_rad, "track_rad");
    need(raw_.temperature_K, "temperature_K");
    need(raw_.roll_rad, "roll_rad");
    need(raw_.mass_kg, "mass_kg");
    need(raw_.fuel_flow_kg_s, "fuel_flow_kg_s");
    if (raw_.altitude_m.size() != n_raw_) throw std::invalid_argument("Preprocess: RawTrajectory has no altitude_m");
  }

  // Without a TAS column, a CAS (or IAS) column gives the true airspeed through
  // the ISA at the row's pressure altitude, with the file's temperature where
  // it has one: an air-relative speed, so no no-wind assumption is needed.
  void ChooseAirspeed() {
    have_cas_ = !AnyFinite(raw_.tas_mps) && AnyFinite(raw_.cas_mps);
    if (have_cas_) tas_from_cas_ = TasFromCasColumn(raw_);
    tas_column_ = have_cas_ ? &tas_from_cas_ : &raw_.tas_mps;
    const bool have_tas = AnyFinite(*tas_column_);
    const bool have_gs = AnyFinite(raw_.groundspeed_mps);
    use_tas_ = have_tas && (opts_.use_tas_column || !have_gs);
    if (have_tas && !opts_.use_tas_column && !have_gs)
      out_.warnings.push_back("use_tas_column is off but the file has no groundspeed values: " +
                              std::string(have_cas_ ? "TAS from CAS" : "TAS") + " used");
    if (!have_tas && !have_gs)
      throw DataError(raw_.file, 0, 0,
                      "no airspeed: the " + std::string(raw_.groundspeed_mps.empty() ? "TAS" : "groundspeed") +
                          " column has no values in " + std::to_string(n_raw_) + " rows");
    speed_ = use_tas_ ? tas_column_ : &raw_.groundspeed_mps;
    out_.airspeed_source =
        !use_tas_ ? AirspeedSource::kGroundspeed : have_cas_ ? AirspeedSource::kCas : AirspeedSource::kTas;
  }

  // The rows inside the physical domain (the constants above), in strictly increasing time.
  void KeepRowsInRange() {
    const std::string altitude_range =
        "altitude out of range [" + Fmt(kMinAltitude_ft) + " ft, " + Fmt(kMaxAltitude_ft) + " ft]";
    const std::string speed_range =
        "speed out of range (" + Fmt(kMinAirspeed_kt) + " kt, " + Fmt(kMaxAirspeed_kt) + " kt)";
    const std::string vr_range = "vertical rate out of range (+-" + Fmt(kMaxVerticalRate_fpm) + " ft/min)";
    const std::string temperature_range =
        "temperature out of range [" + Fmt(kMinAirTemperature_K) + " K, " + Fmt(kMaxAirTemperature_K) + " K]";
    const std::string roll_range = "roll beyond +-" + Fmt(kMaxRoll_deg) + " deg";
    const std::vector<double>& speed = *speed_;
    auto& dropped = out_.dropped;
    idx_.reserve(n_raw_);
    for (size_t i = 0; i < n_raw_; ++i) {
      const double t = raw_.time_s[i], h = raw_.altitude_m[i], v = speed[i];
      const double vr_i = At(vr_, i), tau_i = At(raw_.temperature_K, i);
      if (!std::isfinite(t)) { dropped.Add(DropCode::kMissingValue, "missing time"); continue; }
      if (!std::isfinite(h)) { dropped.Add(DropCode::kMissingValue, "missing altitude"); continue; }
      if (!std::isfinite(v)) { dropped.Add(DropCode::kMissingValue, "missing speed"); continue; }
      if (h < kMinAltitude_m || h > kMaxAltitude_m) { dropped.Add(DropCode::kOutOfRange, altitude_range); continue; }
      if (!(v > kMinAirspeed_mps && v < kMaxAirspeed_mps)) { dropped.Add(DropCode::kOutOfRange, speed_range); continue; }
      if (std::abs(vr_i) > kMaxVerticalRate_mps) { dropped.Add(DropCode::kOutOfRange, vr_range); continue; }  // NaN: no reading
      if (tau_i < kMinAirTemperature_K || tau_i > kMaxAirTemperature_K) { dropped.Add(DropCode::kOutOfRange, temperature_range); continue; }
      if (std::abs(At(raw_.roll_rad, i)) > kMaxRoll_rad) { dropped.Add(DropCode::kOutOfRange, roll_range); continue; }  // NaN: no reading
      if (!idx_.empty() && !(t > raw_.time_s[idx_.back()]))
        throw std::invalid_argument("Preprocess: time_s not strictly increasing at row " + std::to_string(i));
      idx_.push_back(i);
    }
    if (idx_.empty())
      throw DataError(raw_.file, 0, 0,
                      "no usable climb segment: no row has time, altitude and speed in range" + DropSummary(dropped));
    RebuildTimeAndSpeed();
    h_.resize(idx_.size());
    for (size_t k = 0; k < idx_.size(); ++k) h_[k] = raw_.altitude_m[idx_[k]];
  }

  void RebuildTimeAndSpeed() {
    t_.resize(idx_.size());
    v_.resize(idx_.size());
    for (size_t k = 0; k < idx_.size(); ++k) {
      t_[k] = raw_.time_s[idx_[k]];
      v_[k] = (*speed_)[idx_[k]];
    }
  }

  // 25-ft feeds report some values 1 ft low (x24 instead of x25); undo it only when the file
  // is clearly quantised to 25 ft, so genuine 1-ft data are left alone.
  void FixQuantisationArtefact() {
    if (!opts_.fix_quantisation_artefact || h_.size() < 20) return;
    auto remainder_ft = [](double x) {
      const double ft = x / kFoot_m;
      return ft - 25.0 * std::floor(ft / 25.0 + 1e-9);
    };
    size_t on_grid = 0, low = 0;
    for (double x : h_) {
      const double r = remainder_ft(x);
      if (std::abs(r) < 1e-6 || std::abs(r - 25.0) < 1e-6) ++on_grid;
      else if (std::abs(r - 24.0) < 1e-6) ++low;
    }
    if (low == 0 || on_grid + low < 0.9 * h_.size() || low < 0.02 * h_.size()) return;
    for (double& x : h_)
      if (std::abs(remainder_ft(x) - 24.0) < 1e-6) x += kFoot_m;
    out_.assumptions.push_back("altitude: " + std::to_string(low) + " of " + std::to_string(h_.size()) +
                               " values 1 ft below a multiple of 25 ft raised by 1 ft (rounding artefact of "
                               "25-ft-quantised feeds)");
  }

  // Drops the rows marked bad, counted under `reason`.
  void KeepIf(const std::vector<bool>& bad, const std::string& reason) {
    size_t w = 0;
    int n_bad = 0;
    for (size_t k = 0; k < idx_.size(); ++k) {
      if (bad[k]) { ++n_bad; continue; }
      idx_[w] = idx_[k];
      h_[w] = h_[k];
      ++w;
    }
    idx_.resize(w);
    h_.resize(w);
    if (n_bad) out_.dropped.Add(DropCode::kOutlier, reason, n_bad);
    RebuildTimeAndSpeed();
  }

  // Altitude spikes and jumps, vertical-rate and airspeed spikes, against running medians.
  void RemoveOutliers() {
    const double s = opts_.outlier_threshold;
    if (s > 0.0 && idx_.size() >= 7) {
      {  // altitude spikes
        const auto dev = DetrendedDeviation(t_, h_);
        std::vector<bool> bad(idx_.size());
        for (size_t k = 0; k < idx_.size(); ++k) bad[k] = std::abs(dev[k]) > s * kAltitudeSpike_m;
        KeepIf(bad, "altitude spike (> " + Fmt(s * kAltitudeSpike_m / kFoot_m) + " ft off running median)");
      }
      for (int pass = 0; pass < 5 && idx_.size() >= 7; ++pass) {  // jumps between consecutive rows
        const auto dev = DetrendedDeviation(t_, h_);
        std::vector<bool> bad(idx_.size(), false);
        bool any = false;
        for (size_t k = 1; k < idx_.size(); ++k) {
          const double dt = t_[k] - t_[k - 1];
          if (std::abs(h_[k] - h_[k - 1]) > s * (kMaxJumpRate_mps * dt + kJumpAllowance_m)) {
            bad[std::abs(dev[k]) >= std::abs(dev[k - 1]) ? k : k - 1] = true;
            any = true;
          }
        }
        if (!any) break;
        KeepIf(bad, "altitude jump (implausible vertical speed)");
      }
      if (!vr_.empty() && idx_.size() >= 7) {  // vertical-rate spikes
        std::vector<double> r(idx_.size());
        for (size_t k = 0; k < idx_.size(); ++k) r[k] = vr_[idx_[k]];
        const auto med = RunningMedian(r, 3);
        std::vector<bool> bad(idx_.size());
        for (size_t k = 0; k < idx_.size(); ++k)
          bad[k] = std::isfinite(r[k]) && std::abs(r[k] - med[k]) > s * kVrSpike_mps;
        KeepIf(bad, "vertical-rate spike (> " + Fmt(s * kVrSpike_mps / units::kFootPerMinute_mps) +
                        " ft/min off running median)");
      }
      if (idx_.size() >= 7) {  // airspeed spikes
        const auto dev = DetrendedDeviation(t_, v_);
        std::vector<bool> bad(idx_.size());
        for (size_t k = 0; k < idx_.size(); ++k) bad[k] = std::abs(dev[k]) > s * kSpeedSpike_mps;
        KeepIf(bad, std::string(use_tas_ ? "TAS" : "groundspeed") + " spike (> " + Fmt(s * kSpeedSpike_mps / kKnot_mps) +
                        " kt off running median)");
      }
    }
    n_ = idx_.size();
  }

  // The source line of kept row k, for the assumptions.
  std::string LineOf(size_t k) const { return std::to_string(raw_.line.empty() ? 0 : raw_.line[idx_[k]]); }

  // The requested climb through the window, on a 5-row running median of altitude.
  void FindClimbSegment() {
    if (opts_.has_time_segment()) return FindTimeSegment();
    const double floor_m = opts_.climb_floor_ft * kFoot_m, ceil_m = opts_.climb_ceiling_ft * kFoot_m;
    const auto hmed = RunningMedian(h_, 2);
    std::vector<std::pair<size_t, size_t>> climbs;
    long last_below = -1;
    for (size_t k = 0; k < n_; ++k) {
      if (hmed[k] <= floor_m) last_below = static_cast<long>(k);
      else if (hmed[k] >= ceil_m && last_below >= 0) {
        climbs.emplace_back(static_cast<size_t>(last_below), k);
        last_below = -1;
      }
    }
    window_ = Fmt(opts_.climb_floor_ft) + "-" + Fmt(opts_.climb_ceiling_ft) + " ft";
    if (climbs.size() <= static_cast<size_t>(opts_.climb_index)) ThrowNoClimb(climbs.size());
    seg_b_ = climbs[opts_.climb_index].first;
    seg_e_ = climbs[opts_.climb_index].second;
    out_.assumptions.push_back("climb window " + window_ + ": segment from the last row at or below " +
                               Fmt(opts_.climb_floor_ft) + " ft (line " + LineOf(seg_b_) + ", " + Utc(t_[seg_b_]) +
                               " UTC) to the first at or above " + Fmt(opts_.climb_ceiling_ft) + " ft (line " +
                               LineOf(seg_e_) + ", " + Utc(t_[seg_e_]) + " UTC), on a 5-row running median of altitude");
    if (climbs.size() > 1)
      out_.warnings.push_back("the file has " + std::to_string(climbs.size()) + " climbs through " + window_ +
                              "; climb " + std::to_string(opts_.climb_index) + " used");
  }

  // The rows of the requested time segment (a phase of a whole flight).
  void FindTimeSegment() {
    const std::string name = opts_.segment_name.empty() ? "segment" : opts_.segment_name;
    window_ = name + " " + Utc(opts_.segment_start_s) + "-" + Utc(opts_.segment_end_s) + " UTC";
    size_t b = n_, e = 0;
    for (size_t k = 0; k < n_; ++k)
      if (t_[k] >= opts_.segment_start_s && t_[k] <= opts_.segment_end_s) b = std::min(b, k), e = k;
    if (b >= n_ || e <= b)
      throw DataError(raw_.file, 0, 0, "no usable rows in the " + window_ + DropSummary(out_.dropped));
    seg_b_ = b;
    seg_e_ = e;
    out_.assumptions.push_back(name + ": rows from line " + LineOf(b) + " (" + Utc(t_[b]) + " UTC) to line " + LineOf(e) +
                               " (" + Utc(t_[e]) + " UTC), a phase of the whole flight (phases.h)");
  }

  // Altitude gained over rows [b, e] against the vertical_rate column's
  // integral over the same rows (pairs across a gap left out).
  std::pair<double, double> AltitudeAndVerticalRateIntegral(size_t b, size_t e) const {
    double dh = 0.0, dvr = 0.0;
    for (size_t k = b; k < e; ++k) {
      const double a = vr_[idx_[k]], c = vr_[idx_[k + 1]], dt = t_[k + 1] - t_[k];
      if (!std::isfinite(a) || !std::isfinite(c) || dt > opts_.max_gap_s) continue;
      dh += h_[k + 1] - h_[k];
      dvr += 0.5 * (a + c) * dt;
    }
    return {dh, dvr};
  }

  [[noreturn]] void ThrowNoClimb(size_t climbs) const {
    const double lo = *std::min_element(h_.begin(), h_.end()) / kFoot_m;
    const double hi = *std::max_element(h_.begin(), h_.end()) / kFoot_m;
    std::string msg = climbs == 0 ? "no climb through " + window_
                                  : "climb " + std::to_string(opts_.climb_index) + " through " + window_ +
                                        " requested, the file has " + std::to_string(climbs);
    msg += ": altitude range " + Fmt(lo) + "-" + Fmt(hi) + " ft";
    if (climbs == 0 && lo <= opts_.climb_floor_ft && hi >= opts_.climb_ceiling_ft)
      msg += " (the window is crossed, but not climbing)";
    // Metres labelled as feet stay below the window: say so when the vertical rate agrees.
    if (!vr_.empty() && hi < opts_.climb_ceiling_ft && n_ > 0) {
      const auto [dh, dvr] = AltitudeAndVerticalRateIntegral(0, n_ - 1);
      const double ratio = dh / dvr;
      if (std::abs(dvr) > 300.0 && ratio > 0.2 && ratio < 0.45)
        msg += "; the altitudes look like metres labelled as feet (altitude rate / vertical_rate = " +
               Fmt(ratio, 2) + ", 0.3048 expected for metres): check --unit altitude=m";
    }
    throw DataError(raw_.file, 0, 0, msg + DropSummary(out_.dropped));
  }

  // Unit sanity (warnings only): the altitude rate against the reported vertical rate, the speed level.
  void CheckUnits() {
    if (!vr_.empty()) {
      const auto [dh, dvr] = AltitudeAndVerticalRateIntegral(seg_b_, seg_e_);
      if (std::abs(dvr) > 300.0) {
        const double ratio = dh / dvr;
        if (ratio > 0.2 && ratio < 0.45)
          out_.warnings.push_back("altitudes look like metres labelled as feet: altitude rate / vertical_rate = " +
                                  Fmt(ratio, 2) + " (0.3048 expected for metres); check --unit altitude=m");
        else if (ratio < 0.7 || ratio > 1.4)
          out_.warnings.push_back("altitude rate and vertical_rate column disagree (ratio " + Fmt(ratio, 2) +
                                  "): check the units of both columns");
      }
    }
    std::vector<double> seg_v(v_.begin() + seg_b_, v_.begin() + seg_e_ + 1);
    const double med_kt = Median(seg_v) / kKnot_mps;
    // Above 10,000 ft a jet flies faster: the bound is also the TAS of 380 kt
    // CAS (beyond any transport's V_MO) at the segment's median altitude.
    std::vector<double> seg_h(h_.begin() + seg_b_, h_.begin() + seg_e_ + 1);
    const double max_kt =
        std::max(450.0, physics::CasToTas<physics::IsaAtmosphere>(380.0 * kKnot_mps, Median(seg_h), 0.0) / kKnot_mps);
    if (med_kt < 80.0 || med_kt > max_kt)
      out_.warnings.push_back("airspeeds look absurd for " +
                              std::string(opts_.has_time_segment() ? "the " : "a climb through ") + window_ +
                              " (median " + Fmt(med_kt) + " kt): check the speed unit");
  }

  // The uniform grid over the segment, cut to its longest gap-free piece, and
  // the raw samples of that piece's run (including those just outside the segment).
  void LayGrid() {
    std::vector<double> seg_dt;
    for (size_t k = seg_b_; k < seg_e_; ++k) seg_dt.push_back(t_[k + 1] - t_[k]);
    median_dt_ = Median(seg_dt);
    dt_ = opts_.grid_step_s > 0.0 ? opts_.grid_step_s : std::max(1.0, std::round(median_dt_));
    const double t_b = t_[seg_b_], t_e = t_[seg_e_];
    // A timestamp jump inside the segment (years, or garbage epochs) would ask for billions of
    // grid points (15 GB for 1e9 s at 1 s): refuse before allocating, and before the cast.
    const double n_grid_d = std::floor((t_e - t_b + kTimeTol_s) / dt_) + 1.0;
    if (!(n_grid_d <= kMaxGridPoints))
      throw DataError(raw_.file, raw_.line.empty() ? 0 : raw_.line[idx_[seg_e_]], 0,
                      "climb segment spans " + Fmt(t_e - t_b) + " s (" + Fmt(n_grid_d) + " grid points of " +
                          Fmt(dt_) + " s, limit " + Fmt(kMaxGridPoints) +
                          "): timestamps jump; is the file one flight with sorted times?");
    const size_t n_grid = static_cast<size_t>(n_grid_d);
    std::vector<double> grid(n_grid);
    for (size_t g = 0; g < n_grid; ++g) grid[g] = t_b + g * dt_;
    // Gap runs: rows split where consecutive samples are more than max_gap_s apart.
    std::vector<size_t> run_of(n_, 0);
    for (size_t k = 1; k < n_; ++k) run_of[k] = run_of[k - 1] + (t_[k] - t_[k - 1] > opts_.max_gap_s ? 1 : 0);
    std::vector<bool> valid(n_grid, true);
    std::vector<size_t> grid_run(n_grid, 0);
    size_t n_gap_points = 0;
    for (size_t g = 0; g < n_grid; ++g) {
      size_t j = std::upper_bound(t_.begin(), t_.end(), grid[g] + kTimeTol_s) - t_.begin();  // first row after
      const size_t i = j == 0 ? 0 : j - 1;                                                 // last row at/before
      grid_run[g] = run_of[i];
      if (std::abs(grid[g] - t_[i]) < kTimeTol_s) continue;  // on a sample
      if (j >= n_ || t_[j] - t_[i] > opts_.max_gap_s) {
        valid[g] = false;
        ++n_gap_points;
      }
    }
    // A valid stretch never spans a gap, but guard the run change explicitly.
    for (size_t g = 1; g < n_grid; ++g)
      if (valid[g] && valid[g - 1] && grid_run[g] != grid_run[g - 1]) valid[g] = false;
    size_t gb, ge;
    LongestRun(valid, &gb, &ge);
    if (n_gap_points > 0) {
      const std::string reason = "grid points in gaps > " + Fmt(opts_.max_gap_s) + " s";
      out_.dropped.Add(DropCode::kGridGap, reason, static_cast<int>(n_gap_points));
      const size_t outside = n_grid - (ge - gb) - n_gap_points;
      if (outside) out_.dropped.Add(DropCode::kOutsideKeptPiece, kOutsidePiece, static_cast<int>(outside));
      out_.warnings.push_back("segment cut at gaps longer than " + Fmt(opts_.max_gap_s) + " s: kept " +
                              std::to_string(ge - gb) + " of " + std::to_string(n_grid) + " grid points (" +
                              Utc(ge > gb ? grid[gb] : t_b) + "-" + Utc(ge > gb ? grid[ge - 1] : t_e) + " UTC)");
    }
    if (ge - gb < static_cast<size_t>(opts_.min_grid_points))
      throw DataError(raw_.file, 0, 0,
                      "no usable climb segment: " + std::to_string(ge - gb) + " grid points (minimum " +
                          std::to_string(opts_.min_grid_points) + ") after cutting at gaps > " +
                          Fmt(opts_.max_gap_s) + " s" +
                          // Epoch milliseconds read as seconds make every interval 1000 s.
                          (median_dt_ > opts_.max_gap_s &&
                                   std::abs(median_dt_ / 1000.0 - std::round(median_dt_ / 1000.0)) < 0.05
                               ? "; median sampling interval " + Fmt(median_dt_) + " s: milliseconds? (--unit timestamp=ms)"
                               : std::string()));
    const size_t run = grid_run[gb];
    rb_ = 0;
    while (run_of[rb_] != run) ++rb_;
    re_ = rb_;
    while (re_ < n_ && run_of[re_] == run) ++re_;
    t_ref_ = grid[gb];
    for (size_t k = rb_; k < re_; ++k) {
      rt_.push_back(t_[k] - t_ref_);
      rh_.push_back(h_[k]);
      rv_.push_back(v_[k]);
      rtrk_.push_back(At(raw_.track_rad, idx_[k]));
    }
    for (size_t g = gb; g < ge; ++g) te_.push_back(grid[g] - t_ref_);
  }

  // Local polynomial fits of altitude, speed, track and the along-track wind
  // at the grid points; the states from them; the points the model cannot use
  // (no fit, |vs| >= airspeed, lift beyond any wing, flaps out) dropped and counted.
  void FitStates() {
    fo_.order = opts_.poly_order;
    // Sparse data: keep poly_order + 2 sampling intervals in the window.
    fo_.window_s = std::max(opts_.smoothing_window_s, (opts_.poly_order + 2) * median_dt_);
    fo_.max_window_s = 3.0 * fo_.window_s;
    const auto fh = LocalPolynomialFit(rt_, rh_, te_, fo_);
    const auto fv = LocalPolynomialFit(rt_, rv_, te_, fo_);
    have_track_ = AnyFinite(rtrk_);
    std::vector<LocalFit> ftrk;
    if (have_track_) ftrk = LocalPolynomialFit(rt_, UnwrapAngles(rtrk_), te_, fo_);
    // The along-track wind W = groundspeed - TAS at the raw samples that have both
    // (cos gamma > 0.99 in a climb: the horizontal TAS is TAS to within 1 %), fitted
    // like the states; its rate is the wind-shear part of the inertial acceleration.
    if (use_tas_ && opts_.wind_shear_from_groundspeed && AnyFinite(raw_.groundspeed_mps)) {
      std::vector<double> wt, wv;
      for (size_t k = rb_; k < re_; ++k) {
        const double gs = At(raw_.groundspeed_mps, idx_[k]);
        if (std::isfinite(gs) && std::isfinite(v_[k])) wt.push_back(t_[k] - t_ref_), wv.push_back(gs - v_[k]);
      }
      if (wt.size() >= static_cast<size_t>(opts_.poly_order + 2)) fw_ = LocalPolynomialFit(wt, wv, te_, fo_);
    }

    const size_t m = te_.size();
    alt_.assign(m, 0.0), vs_.assign(m, 0.0), tas_.assign(m, 0.0), acc_.assign(m, 0.0), gam_.assign(m, 0.0),
        trate_.assign(m, 0.0);
    std::vector<bool> ok(m, true);
    size_t n_nofit = 0, n_steep = 0, n_lift = 0;
    clean_check_ = opts_.lift_check_wing_area_m2 > 0.0 && opts_.clean_check_max_mass_kg > 0.0 &&
                   opts_.max_clean_lift_coefficient > 0.0;
    for (size_t g = 0; g < m; ++g) {
      if (fh[g].n == 0 || fv[g].n == 0) { ok[g] = false; ++n_nofit; continue; }
      alt_[g] = fh[g].value;
      vs_[g] = fh[g].d1;
      if (use_tas_) {
        tas_[g] = fv[g].value;
        acc_[g] = fv[g].d1;
      } else {  // path speed with no wind; d/dt by the chain rule
        const double gs = fv[g].value;
        tas_[g] = std::sqrt(gs * gs + vs_[g] * vs_[g]);
        acc_[g] = (gs * fv[g].d1 + vs_[g] * fh[g].d2) / tas_[g];
      }
      if (!(tas_[g] > std::abs(vs_[g]))) { ok[g] = false; ++n_steep; continue; }
      gam_[g] = std::asin(vs_[g] / tas_[g]);
      if (opts_.lift_check_wing_area_m2 > 0.0) {
        // C_L per kilogram of mass; ISA density: a real day's differs by a few percent, far
        // inside both thresholds' margins.
        const double q_Pa = 0.5 * physics::IsaAtmosphere::Density(alt_[g], 0.0) * tas_[g] * tas_[g];
        const double cl_per_kg = physics::kG0_mps2 * std::cos(gam_[g]) / (q_Pa * opts_.lift_check_wing_area_m2);
        if (opts_.lift_check_min_mass_kg > 0.0 && !(opts_.lift_check_min_mass_kg * cl_per_kg <= kMaxLiftCoefficient)) {
          ok[g] = false, ++n_lift;
          continue;
        }
        if (clean_check_ && !(opts_.clean_check_max_mass_kg * cl_per_kg <= opts_.max_clean_lift_coefficient)) {
          ok[g] = false, ++n_flaps_;
          continue;
        }
      }
      trate_[g] = have_track_ && ftrk[g].n > 0 ? ftrk[g].d1 : std::nan("");
    }
    auto& dropped = out_.dropped;
    if (n_nofit)
      dropped.Add(DropCode::kTooFewSamples, "grid points without enough samples for the fit", static_cast<int>(n_nofit));
    if (n_steep)
      dropped.Add(DropCode::kSteeperThanAirspeed, "grid points with |vs| >= airspeed", static_cast<int>(n_steep));
    if (n_lift)
      dropped.Add(DropCode::kLiftBeyondAnyWing,
                  "grid points needing a lift coefficient above " + Fmt(kMaxLiftCoefficient) + " at OEW",
                  static_cast<int>(n_lift));
    if (n_flaps_)
      dropped.Add(DropCode::kHighLiftDevices,
                  "grid points flown with flaps or slats out (C_L above " +
                      Fmt(opts_.max_clean_lift_coefficient, 2) + " at MTOW)",
                  static_cast<int>(n_flaps_));
    LongestRun(ok, &ob_, &oe_);
    if (oe_ - ob_ < m) {
      const size_t outside = m - (oe_ - ob_) - n_nofit - n_steep - n_lift - n_flaps_;
      if (outside) dropped.Add(DropCode::kOutsideKeptPiece, kOutsidePiece, static_cast<int>(outside));
    }
    if (oe_ - ob_ < static_cast<size_t>(opts_.min_grid_points))
      throw DataError(raw_.file, 0, 0,
                      "no usable climb segment: " + std::to_string(oe_ - ob_) + " usable grid points (minimum " +
                          std::to_string(opts_.min_grid_points) + ")" + DropSummary(dropped) +
                          (n_lift ? "; the airspeeds are too low for the aircraft's weight: check the speed unit"
                           : n_flaps_ ? "; the climb is flown below the minimum clean speed (--max-clean-cl 0 keeps "
                                        "those points)"
                                      : std::string()));
  }

  // The states on the usable grid, and each observed column interpolated to it.
  void WriteOutputs() {
    t0_ = t_ref_ + te_[ob_];
    out_.t0_epoch_s = t0_;
    out_.dt_s = dt_;
    std::vector<double> abs_t(rt_.size());
    for (size_t k = 0; k < rt_.size(); ++k) abs_t[k] = rt_[k] + t_ref_ - t0_;
    auto obs = [&](const std::vector<double>& col) {
      std::vector<double> y(re_ - rb_);
      for (size_t k = rb_; k < re_; ++k) y[k - rb_] = At(col, idx_[k]);
      std::vector<double> r;
      for (size_t g = ob_; g < oe_; ++g) r.push_back(Interp(abs_t, y, te_[g] + t_ref_ - t0_));
      return r;
    };
    for (size_t g = ob_; g < oe_; ++g) {
      out_.time_s.push_back(te_[g] + t_ref_ - t0_);
      out_.altitude_m.push_back(alt_[g]);
      out_.tas_mps.push_back(tas_[g]);
      out_.accel_mps2.push_back(acc_[g]);
      out_.vs_mps.push_back(vs_[g]);
      out_.gamma_rad.push_back(gam_[g]);
      if (have_track_) out_.track_rate_radps.push_back(trate_[g]);
      if (!fw_.empty()) out_.wind_accel_mps2.push_back(fw_[g].n > 0 ? fw_[g].d1 : 0.0);
    }
    // the cleaned (artefact-corrected) altitudes
    for (size_t g = ob_; g < oe_; ++g) out_.altitude_obs_m.push_back(Interp(abs_t, rh_, te_[g] + t_ref_ - t0_));
    out_.groundspeed_obs_mps = obs(raw_.groundspeed_mps);  // NaN throughout if the file has none
    if (!vr_.empty()) out_.vs_obs_mps = obs(vr_);
    if (!raw_.temperature_K.empty()) out_.temperature_obs_K = obs(raw_.temperature_K);
    if (!raw_.mass_kg.empty()) out_.mass_obs_kg = obs(raw_.mass_kg);
    if (opts_.fuel_flow_engines > 0 && !raw_.fuel_flow_kg_s.empty()) {
      out_.fuel_used_obs_kg = obs(RecordedFuelUsed(raw_, opts_.fuel_flow_engines));
      out_.assumptions.push_back(
          HasRecordedFuel(out_)
              ? "fuel burn from the recorded fuel flow (each value for " + Fmt(opts_.fuel_flow_engines, 0) +
                    (opts_.fuel_flow_engines == 1 ? " engine: the total)" : " engines: per engine)")
              : "recorded fuel flow has gaps over " + Fmt(kMaxFuelFlowGap_s, 0) +
                    " s in this segment: fuel burn from the engine model");
    }
    if (!raw_.roll_rad.empty()) {
      out_.load_factor = obs(raw_.roll_rad);
      for (double& n : out_.load_factor) {
        if (!std::isfinite(n)) ++roll_missing_;
        n = std::isfinite(n) ? 1.0 / std::cos(n) : 1.0;
      }
    }
    if (use_tas_) {
      out_.tas_obs_mps = obs(*tas_column_);
    } else {  // the observed counterpart of the path speed
      out_.tas_obs_mps.resize(out_.size());
      for (size_t g = 0; g < out_.size(); ++g) {
        const double gs = out_.groundspeed_obs_mps[g];
        const double w =
            !out_.vs_obs_mps.empty() && std::isfinite(out_.vs_obs_mps[g]) ? out_.vs_obs_mps[g] : out_.vs_mps[g];
        out_.tas_obs_mps[g] = std::sqrt(gs * gs + w * w);
      }
    }
  }

  void DescribeAssumptions() {
    auto& a = out_.assumptions;
    a.push_back("uniform grid: dt = " + Fmt(dt_, dt_ == std::round(dt_) ? 0 : 3) + " s" +
                (opts_.grid_step_s > 0.0 ? "" : " (median sampling interval " + Fmt(median_dt_, 1) + " s)") + ", " +
                std::to_string(out_.size()) + " points from " + Utc(t0_) + " UTC");
    if (clean_check_)
      a.push_back("clean configuration: grid points with C_L above " + Fmt(opts_.max_clean_lift_coefficient, 2) +
                  " at MTOW (" + Fmt(opts_.clean_check_max_mass_kg, 0) + " kg) left out: " + std::to_string(n_flaps_) +
                  " of " + std::to_string(te_.size()));
    a.push_back("smoothing: local polynomial of order " + std::to_string(opts_.poly_order) +
                " fitted by least squares to the raw samples within " + Fmt(fo_.window_s, 0) +
                " s around each grid point");
    if (use_tas_ && have_cas_)
      a.push_back(std::string("airspeed: TAS from the CAS column through the ISA at the pressure altitude, ") +
                  (raw_.temperature_K.empty() ? "ISA temperature" : "the file's temperature"));
    else if (use_tas_)
      a.push_back("airspeed: TAS column");
    if (!out_.temperature_obs_K.empty())
      a.push_back("temperature: the file's static air temperature sets the air and turns the "
                  "pressure-altitude rate into the geometric climb rate (times T / T_ISA)");
    if (!out_.load_factor.empty())
      a.push_back("roll: the lift carries the load factor 1 / cos(roll) of the roll column" +
                  (roll_missing_ > 0 ? "; wings level at the " + std::to_string(roll_missing_) +
                                           " grid points without a roll reading"
                                     : std::string()));
    if (!out_.wind_accel_mps2.empty())
      a.push_back("wind shear: the along-track wind's rate d(groundspeed - TAS)/dt is part of the "
                  "acceleration in the energy balance");
    else if (use_tas_)
      a.push_back("wind shear: none (no groundspeed beside the airspeed); acceleration dTAS/dt");
    else
      a.push_back("no wind: airspeed taken as sqrt(groundspeed^2 + vertical_speed^2)");
  }

  const RawTrajectory& raw_;
  const PreprocessOptions& opts_;
  const size_t n_raw_;
  const std::vector<double>& vr_;  // the vertical_rate column (may be empty)
  FlightSeries out_;
  // airspeed
  bool have_cas_ = false, use_tas_ = false;
  std::vector<double> tas_from_cas_;
  const std::vector<double>* tas_column_ = nullptr;  // TAS, or TAS from CAS
  const std::vector<double>* speed_ = nullptr;       // the speed used: the TAS column or groundspeed
  // cleaned rows: raw indices, and their time, altitude and speed
  std::vector<size_t> idx_;
  std::vector<double> t_, h_, v_;
  size_t n_ = 0;
  // climb segment (indices into the cleaned rows) and grid
  std::string window_;
  size_t seg_b_ = 0, seg_e_ = 0;
  double median_dt_ = 0, dt_ = 0, t_ref_ = 0, t0_ = 0;
  size_t rb_ = 0, re_ = 0;                  // cleaned rows of the grid's gap-free run
  std::vector<double> rt_, rh_, rv_, rtrk_;  // their time (from t_ref_), altitude, speed, track
  std::vector<double> te_;                   // grid times (from t_ref_)
  // fitted states on the grid, and the usable piece [ob_, oe_)
  LocalFitOptions fo_;
  std::vector<LocalFit> fw_;
  bool have_track_ = false, clean_check_ = false;
  std::vector<double> alt_, vs_, tas_, acc_, gam_, trate_;
  size_t n_flaps_ = 0, ob_ = 0, oe_ = 0;
  int roll_missing_ = 0;
};

}  // namespace

FlightSeries Preprocess(const RawTrajectory& raw, const PreprocessOptions& opts) {
  std::string why;
  if (!opts.Validate(&why)) throw std::invalid_argument("Preprocess: " + why);
  return Preprocessor(raw, opts).Run();
}

}  // namespace ste::trajectory
