// Trajectory CSV writer: see include/ste/io/trajectory_writer.h.
#include "ste/io/trajectory_writer.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ste/io/atomic_file.h"
#include "ste/units.h"

namespace ste::io {
namespace {

// Civil date of a day count since 1970-01-01 (H. Hinnant's algorithm; proleptic Gregorian).
void CivilFromDays(int64_t z, int* y, unsigned* m, unsigned* d) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t yy = static_cast<int64_t>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  *d = doy - (153 * mp + 2) / 5 + 1;
  *m = mp < 10 ? mp + 3 : mp - 9;
  *y = static_cast<int>(yy + (*m <= 2 ? 1 : 0));
}

std::string CsvText(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

bool OnGrid(double t, double scale) {
  const double x = t * scale;
  return std::fabs(x - std::round(x)) < 1e-3;
}

}  // namespace

std::string FormatIsoTimestamp(double epoch_s, int decimals) {
  const double scale = decimals >= 6 ? 1e6 : decimals >= 3 ? 1e3 : 1.0;
  const int digits = decimals >= 6 ? 6 : decimals >= 3 ? 3 : 0;
  const int64_t ticks = static_cast<int64_t>(std::llround(epoch_s * scale));
  const int64_t per_sec = static_cast<int64_t>(scale);
  int64_t secs = ticks / per_sec, frac = ticks % per_sec;
  if (frac < 0) { frac += per_sec; secs -= 1; }
  int64_t days = secs / 86400, sod = secs % 86400;
  if (sod < 0) { sod += 86400; days -= 1; }
  int y;
  unsigned mo, d;
  CivilFromDays(days, &y, &mo, &d);
  char buf[64];
  const int hh = static_cast<int>(sod / 3600), mm = static_cast<int>(sod / 60 % 60), ss = static_cast<int>(sod % 60);
  if (digits == 0) {
    std::snprintf(buf, sizeof buf, "%04d-%02u-%02u %02d:%02d:%02d+00:00", y, mo, d, hh, mm, ss);
  } else {
    std::snprintf(buf, sizeof buf, "%04d-%02u-%02u %02d:%02d:%02d.%0*lld+00:00", y, mo, d, hh, mm, ss, digits,
                  static_cast<long long>(frac));
  }
  return buf;
}

std::string FormatCsvNumber(double v) {
  if (std::isnan(v)) return "";
  if (v == 0.0) v = 0.0;  // no "-0"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  std::string s = buf;
  if (s == "-0") s = "0";
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

void WriteTrajectoryCsv(const trajectory::RawTrajectory& t, std::ostream& out) {
  const size_t n = t.time_s.size();
  struct Col {
    std::string name;
    const std::vector<double>* v;
    double scale;  // SI value / scale = file value
  };
  std::vector<Col> cols;
  auto add = [&](const char* name, const std::vector<double>& v, double scale, bool required) {
    if (v.empty() && !required) return;
    if (v.size() != n)
      throw std::invalid_argument(std::string("WriteTrajectoryCsv: column ") + name + " has " +
                                  std::to_string(v.size()) + " values, time_s has " + std::to_string(n));
    cols.push_back({name, &v, scale});
  };
  add("latitude", t.latitude_deg, 1.0, false);
  add("longitude", t.longitude_deg, 1.0, false);
  add("altitude", t.altitude_m, units::kFoot_m, true);
  add("geoaltitude", t.geoaltitude_m, units::kFoot_m, false);
  add("groundspeed", t.groundspeed_mps, units::kKnot_mps, false);
  add("track", t.track_rad, units::kDeg_rad, false);
  add("vertical_rate", t.vertical_rate_mps, units::kFootPerMinute_mps, false);
  add("TAS", t.tas_mps, units::kKnot_mps, false);
  add("temperature", t.temperature_K, 1.0, false);
  add("roll", t.roll_rad, units::kDeg_rad, false);

  int decimals = 0;
  for (double x : t.time_s) {
    if (!std::isfinite(x)) throw std::invalid_argument("WriteTrajectoryCsv: non-finite time");
    if (!OnGrid(x, 1.0)) decimals = std::max(decimals, OnGrid(x, 1e3) ? 3 : 6);
  }
  out << "timestamp,icao24,callsign,typecode";
  for (const auto& c : cols) out << ',' << c.name;
  out << '\n';
  const std::string ids = "," + CsvText(t.icao24) + "," + CsvText(t.callsign) + "," + CsvText(t.typecode);
  for (size_t i = 0; i < n; ++i) {
    out << FormatIsoTimestamp(t.time_s[i], decimals) << ids;
    for (const auto& c : cols) out << ',' << FormatCsvNumber((*c.v)[i] / c.scale);
    out << '\n';
  }
}

void WriteTrajectoryCsv(const trajectory::RawTrajectory& traj, const std::string& path) {
  std::ostringstream text;
  WriteTrajectoryCsv(traj, text);  // validates before anything touches the disk
  AtomicFile f(path);
  f.stream() << text.str();
  f.Commit();
}

}  // namespace ste::io
