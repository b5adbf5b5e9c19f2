// Trajectory CSV reader: one streaming pass, SI conversion at the boundary.
#include "internal/text.h"
#include "ste/io/trajectory_csv.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "io/input_stream.h"
#include "ste/units.h"

namespace ste::io {
namespace {

using internal::Trim;
using trajectory::DropCode;
using internal::Lower;
using internal::ShortPrefix;
using internal::Upper;

using trajectory::RawTrajectory;

// ---------------------------------------------------------------- text helpers

bool HasControlBytes(const std::string& s) {
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == 0 || (c < 0x20 && c != '\t' && c != '\r' && c != '\n')) return true;
  }
  return false;
}

std::string Quoted(const std::string& s) { return "'" + ShortPrefix(s, 40) + "'"; }

enum class NumParse { kOk, kMissing, kNonFinite, kGarbage };

// Numbers as written by pandas/traffic; "NaN", "inf", "None", "NA" are missing values.
NumParse ParseNumber(const std::string& raw, bool decimal_comma, double* out) {
  *out = trajectory::kMissing;
  const char* b = raw.data();
  const char* e = raw.data() + raw.size();
  while (b < e && std::isspace(static_cast<unsigned char>(*b))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(e[-1]))) --e;
  if (b == e) return NumParse::kMissing;
  if (*b == '+') ++b;
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec == std::errc() && ptr == e) {
    if (!std::isfinite(v)) return NumParse::kNonFinite;
    *out = v;
    return NumParse::kOk;
  }
  if (ec == std::errc::result_out_of_range) return NumParse::kNonFinite;
  std::string s(b, e);
  const std::string l = Lower(s);
  if (l == "na" || l == "n/a" || l == "none" || l == "null") return NumParse::kNonFinite;
  if (decimal_comma && s.find(',') != std::string::npos && s.find('.') == std::string::npos) {
    std::replace(s.begin(), s.end(), ',', '.');
    auto [p2, ec2] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec2 == std::errc() && p2 == s.data() + s.size() && std::isfinite(v)) {
      *out = v;
      return NumParse::kOk;
    }
  }
  return NumParse::kGarbage;
}

// ---------------------------------------------------------------- timestamps

// Days since 1970-01-01 of a proleptic Gregorian date (era arithmetic, 400-year cycles).
long long DaysFromCivil(long long y, int m, int d) {
  y -= m <= 2 ? 1 : 0;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const long long yoe = y - era * 400;
  const long long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const long long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

// The inverse of DaysFromCivil: year, month (1-12) and day (1-31) of a day count.
void CivilFromDays(long long z, long long* y, int* m, int* d) {
  z += 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const long long doe = z - era * 146097;
  const long long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const long long mp = (5 * doy + 2) / 153;
  *d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  *m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  *y = yoe + era * 400 + (*m <= 2 ? 1 : 0);
}

int DaysInMonth(int y, int m) {
  static const int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return m == 2 && leap ? 29 : kDays[m - 1];
}

bool ReadDigits(const std::string& s, size_t* i, int n, int* out) {
  if (*i + n > s.size()) return false;
  int v = 0;
  for (int k = 0; k < n; ++k) {
    const char c = s[*i + k];
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  *i += n;
  *out = v;
  return true;
}

bool ParseIso(const std::string& s, double* epoch_s) {
  size_t i = 0;
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, sec = 0;
  if (!ReadDigits(s, &i, 4, &y) || i >= s.size() || s[i++] != '-') return false;
  if (!ReadDigits(s, &i, 2, &mo) || i >= s.size() || s[i++] != '-') return false;
  if (!ReadDigits(s, &i, 2, &d)) return false;
  if (i >= s.size() || (s[i] != 'T' && s[i] != 't' && s[i] != ' ')) return false;
  ++i;
  if (!ReadDigits(s, &i, 2, &h) || i >= s.size() || s[i++] != ':') return false;
  if (!ReadDigits(s, &i, 2, &mi)) return false;
  double frac = 0.0;
  if (i < s.size() && s[i] == ':') {
    ++i;
    if (!ReadDigits(s, &i, 2, &sec)) return false;
    if (i < s.size() && (s[i] == '.' || s[i] == ',')) {
      ++i;
      double scale = 0.1;
      const size_t start = i;
      while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
        frac += (s[i] - '0') * scale;
        scale *= 0.1;
        ++i;
      }
      if (i == start) return false;
    }
  }
  if (mo < 1 || mo > 12 || d < 1 || d > DaysInMonth(y, mo) || h > 23 || mi > 59 || sec > 60) return false;
  while (i < s.size() && s[i] == ' ') ++i;
  int offset_s = 0;
  if (i < s.size()) {
    const std::string rest = s.substr(i);
    if (rest == "Z" || rest == "z" || rest == "UTC" || rest == "GMT") {
      i = s.size();
    } else if (s[i] == '+' || s[i] == '-') {
      const int sign = s[i] == '+' ? 1 : -1;
      ++i;
      int oh = 0, om = 0;
      if (!ReadDigits(s, &i, 2, &oh)) return false;
      if (i < s.size() && s[i] == ':') ++i;
      if (i < s.size() && !ReadDigits(s, &i, 2, &om)) return false;
      if (i != s.size() || oh > 23 || om > 59) return false;
      offset_s = sign * (oh * 3600 + om * 60);
    } else {
      return false;
    }
  }
  const long long days = DaysFromCivil(y, mo, d);
  // Local time = UTC + offset, so UTC = local - offset.
  *epoch_s = static_cast<double>(days * 86400LL + h * 3600LL + mi * 60LL + sec - offset_s) + frac;
  return true;
}

// ---------------------------------------------------------------- column table

enum class Kind { kTime, kText, kNumeric };
enum class Dim { kNone, kTime, kLength, kSpeed, kVerticalRate, kAngle, kTemperature, kMass, kMassFlow, kPlain };

struct ColumnDef {
  const char* name;
  std::vector<std::string> aliases;  // header names, by priority
  Kind kind;
  Dim dim;
  std::vector<double> RawTrajectory::*target;  // numeric columns
  std::string RawTrajectory::*text_target;     // text columns
};

const std::vector<ColumnDef>& Columns() {
  static const std::vector<ColumnDef> kCols = {
      {"timestamp", {"timestamp"}, Kind::kTime, Dim::kTime, &RawTrajectory::time_s, nullptr},
      {"altitude", {"altitude"}, Kind::kNumeric, Dim::kLength, &RawTrajectory::altitude_m, nullptr},
      {"groundspeed", {"groundspeed"}, Kind::kNumeric, Dim::kSpeed, &RawTrajectory::groundspeed_mps, nullptr},
      {"vertical_rate", {"vertical_rate"}, Kind::kNumeric, Dim::kVerticalRate, &RawTrajectory::vertical_rate_mps,
       nullptr},
      {"track", {"track"}, Kind::kNumeric, Dim::kAngle, &RawTrajectory::track_rad, nullptr},
      {"typecode", {"typecode"}, Kind::kText, Dim::kNone, nullptr, &RawTrajectory::typecode},
      {"icao24", {"icao24"}, Kind::kText, Dim::kNone, nullptr, &RawTrajectory::icao24},
      {"callsign", {"callsign"}, Kind::kText, Dim::kNone, nullptr, &RawTrajectory::callsign},
      {"latitude", {"latitude"}, Kind::kNumeric, Dim::kPlain, &RawTrajectory::latitude_deg, nullptr},
      {"longitude", {"longitude"}, Kind::kNumeric, Dim::kPlain, &RawTrajectory::longitude_deg, nullptr},
      {"geoaltitude", {"geoaltitude"}, Kind::kNumeric, Dim::kLength, &RawTrajectory::geoaltitude_m, nullptr},
      {"tas", {"TAS", "tas"}, Kind::kNumeric, Dim::kSpeed, &RawTrajectory::tas_mps, nullptr},
      {"cas", {"CAS", "cas", "IAS", "ias"}, Kind::kNumeric, Dim::kSpeed, &RawTrajectory::cas_mps, nullptr},
      {"mach", {"Mach", "mach"}, Kind::kNumeric, Dim::kPlain, &RawTrajectory::mach, nullptr},
      {"heading", {"heading"}, Kind::kNumeric, Dim::kAngle, &RawTrajectory::heading_rad, nullptr},
      {"roll", {"roll", "bank"}, Kind::kNumeric, Dim::kAngle, &RawTrajectory::roll_rad, nullptr},
      {"temperature", {"temperature"}, Kind::kNumeric, Dim::kTemperature, &RawTrajectory::temperature_K, nullptr},
      {"wind_speed", {"wind_speed", "windspeed"}, Kind::kNumeric, Dim::kSpeed, &RawTrajectory::wind_speed_mps,
       nullptr},
      {"wind_direction", {"wind_direction", "winddirection"}, Kind::kNumeric, Dim::kAngle,
       &RawTrajectory::wind_direction_rad, nullptr},
      {"mass", {"mass"}, Kind::kNumeric, Dim::kMass, &RawTrajectory::mass_kg, nullptr},
      {"fuelflow", {"fuelflow", "fuel_flow"}, Kind::kNumeric, Dim::kMassFlow, &RawTrajectory::fuel_flow_kg_s,
       nullptr},
  };
  return kCols;
}

const ColumnDef* FindDef(const std::string& name) {
  for (const auto& c : Columns())
    if (name == c.name) return &c;
  return nullptr;
}

// Linear map value -> SI: si = scale * v + offset.
struct UnitMap {
  double scale = 1.0, offset = 0.0;
  bool epoch_ms = false;
};

bool LookupUnit(Dim dim, const std::string& unit_in, UnitMap* out) {
  const std::string u = Lower(Trim(unit_in));
  UnitMap m;
  auto set = [&](double s) { m.scale = s; return true; };
  bool ok = false;
  switch (dim) {
    case Dim::kTime:
      if (u == "iso" || u == "s" || u == "epoch") ok = true;
      else if (u == "ms") { m.epoch_ms = true; ok = true; }
      break;
    case Dim::kLength:
      if (u == "ft") ok = set(units::kFoot_m);
      else if (u == "m") ok = set(1.0);
      else if (u == "km") ok = set(1000.0);
      break;
    case Dim::kSpeed:
      if (u == "kt" || u == "kts" || u == "knot" || u == "knots") ok = set(units::kKnot_mps);
      else if (u == "m/s" || u == "mps") ok = set(1.0);
      else if (u == "km/h" || u == "kmh" || u == "kph") ok = set(1.0 / 3.6);
      else if (u == "mph") ok = set(0.44704);
      break;
    case Dim::kVerticalRate:
      if (u == "ft/min" || u == "fpm") ok = set(units::kFootPerMinute_mps);
      else if (u == "m/s" || u == "mps") ok = set(1.0);
      else if (u == "ft/s" || u == "fps") ok = set(units::kFoot_m);
      break;
    case Dim::kAngle:
      if (u == "deg") ok = set(units::kDeg_rad);
      else if (u == "rad") ok = set(1.0);
      break;
    case Dim::kTemperature:
      if (u == "k") ok = set(1.0);
      else if (u == "degc" || u == "c") { m.offset = 273.15; ok = true; }
      break;
    case Dim::kMass:
      if (u == "kg") ok = set(1.0);
      else if (u == "t") ok = set(1000.0);
      else if (u == "lb" || u == "lbs") ok = set(0.45359237);
      break;
    case Dim::kMassFlow:
      if (u == "kg/h") ok = set(1.0 / 3600.0);
      else if (u == "kg/s") ok = set(1.0);
      else if (u == "lb/h") ok = set(0.45359237 / 3600.0);
      else if (u == "t/h") ok = set(1000.0 / 3600.0);
      break;
    case Dim::kPlain:
      ok = u.empty() || u == "1" || u == "deg";
      break;
    case Dim::kNone:
      break;
  }
  if (ok) *out = m;
  return ok;
}

UnitMap DefaultUnit(Dim dim) {
  UnitMap m;
  switch (dim) {
    case Dim::kLength: m.scale = units::kFoot_m; break;
    case Dim::kSpeed: m.scale = units::kKnot_mps; break;
    case Dim::kVerticalRate: m.scale = units::kFootPerMinute_mps; break;
    case Dim::kAngle: m.scale = units::kDeg_rad; break;
    case Dim::kMassFlow: m.scale = 1.0 / 3600.0; break;  // kg/h, as recorder exports give it
    default: break;
  }
  return m;
}

std::string FileTooLarge(unsigned long long max_bytes) {
  const std::string limit = max_bytes >= (1ULL << 20) ? std::to_string(max_bytes >> 20) + " MiB"
                                                        : std::to_string(max_bytes) + " bytes";
  return "file larger than the limit of " + limit + " (ste_fit --max-file-mb raises it); is this one flight?";
}

// Only regular files are read: a FIFO would block (and ignore signals) and a device such as
// /dev/zero never ends. A file over the size limit is refused before it is read.
void CheckRegularFileWithin(const std::string& path, unsigned long long max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec) throw DataError(path, 0, 0, "cannot read file status (" + ec.message() + ")", ErrorKind::kNoInput);
  if (!fs::is_regular_file(st))
    throw DataError(path, 0, 0, "not a regular file (a FIFO, device or socket): only regular files are read",
                    ErrorKind::kNoInput);
  const auto size = fs::file_size(path, ec);
  if (!ec && size > max_bytes) throw DataError(path, 0, 0, FileTooLarge(max_bytes));
}

bool SplitSpec(const std::string& spec, std::string* key, std::string* value, std::string* why) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos) {
    if (why) *why = "expected name=value, got '" + spec + "'";
    return false;
  }
  *key = Lower(Trim(spec.substr(0, eq)));
  *value = Trim(spec.substr(eq + 1));
  if (key->empty() || value->empty()) {
    if (why) *why = "expected name=value with both parts non-empty, got '" + spec + "'";
    return false;
  }
  return true;
}

// How much of a header line a message may echo.
constexpr size_t kMaxEchoedHeaderBytes = 300;

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size() && s.size() <= kMaxEchoedHeaderBytes; ++i) {
    if (i) s += ", ";
    s += names[i].empty() ? "(unnamed)" : names[i];
  }
  return ShortPrefix(s, kMaxEchoedHeaderBytes);
}

// The header's names as a message may list them: only when they look like column names, so
// that the first line of a file that is not a table (a password file, a key) is never echoed.
std::string ColumnsFound(const std::vector<std::string>& header) {
  if (!LooksLikeColumnNames(header))
    return "the first line does not look like column names (" + std::to_string(header.size()) +
           " field(s)); is this a trajectory CSV file?";
  return "columns found: " + JoinNames(header);
}

}  // namespace

bool LooksLikeColumnNames(const std::vector<std::string>& header) {
  // Column names are short words: letters, digits, spaces and a little punctuation; anything
  // else (':', '$', '=', '+', control bytes) is data.
  constexpr size_t kMaxNameBytes = 64;
  for (const auto& name : header) {
    if (name.size() > kMaxNameBytes) return false;
    for (char ch : name) {
      const unsigned char c = static_cast<unsigned char>(ch);
      const bool punctuation = c != 0 && std::strchr(" _-./()[]%#'\"", c) != nullptr;  // strchr finds '\0'
      if (!(std::isalnum(c) || c >= 0x80 || punctuation)) return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------- options

const std::vector<std::string>& TrajectoryColumnNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> v;
    for (const auto& c : Columns()) v.push_back(c.name);
    return v;
  }();
  return kNames;
}

bool CsvReadOptions::AddColumnSpec(const std::string& spec, std::string* why) {
  std::string key, value;
  if (!SplitSpec(spec, &key, &value, why)) return false;
  if (!FindDef(key)) {
    if (why) *why = "unknown column name '" + key + "' in '" + spec + "'; known: " + JoinNames(TrajectoryColumnNames());
    return false;
  }
  columns[key] = value;
  return true;
}

bool CsvReadOptions::AddUnitSpec(const std::string& spec, std::string* why) {
  std::string key, value;
  if (!SplitSpec(spec, &key, &value, why)) return false;
  units[key] = value;
  return Validate(why);
}

bool CsvReadOptions::Validate(std::string* why) const {
  for (const auto& [name, source] : columns) {
    if (!FindDef(name)) {
      if (why) *why = "column map: unknown column name '" + name + "'; known: " + JoinNames(TrajectoryColumnNames());
      return false;
    }
    if (Trim(source).empty()) {
      if (why) *why = "column map: empty header name for '" + name + "'";
      return false;
    }
  }
  for (const auto& [name, unit] : units) {
    const ColumnDef* def = FindDef(name);
    if (!def) {
      if (why) *why = "unit override: unknown column name '" + name + "'";
      return false;
    }
    UnitMap m;
    if (!LookupUnit(def->dim, unit, &m)) {
      if (why) *why = "unit override: unit '" + unit + "' not accepted for column '" + name + "'";
      return false;
    }
  }
  if (delimiter == '"' || delimiter == '\n' || delimiter == '\r') {
    if (why) *why = "delimiter must not be a quote or a line break";
    return false;
  }
  return true;
}

// ---------------------------------------------------------------- CSV records

bool CsvRecordReader::ReadLine(std::string* s, bool* too_long) {
  *too_long = false;
  s->clear();
  if (size_limit_hit_) return false;
  // One line of at most kMaxLineBytes (+1 to tell "exactly at the limit" from "over it"),
  // then the rest of an over-long line is skipped without being stored.
  buffer_.resize(kMaxLineBytes + 2);
  in_.getline(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  const std::streamsize got = in_.gcount();
  if (got == 0 && in_.eof()) return false;
  bytes_read_ += static_cast<unsigned long long>(got);
  size_t stored = static_cast<size_t>(got);
  if (in_.fail() && !in_.eof()) {  // buffer full before the end of the line
    in_.clear();
    for (int c = in_.rdbuf()->sbumpc(); c != std::char_traits<char>::eof() && c != '\n';
         c = in_.rdbuf()->sbumpc()) {
      if (++bytes_read_ > max_bytes_) break;
    }
  } else if (!in_.eof()) {
    --stored;  // the '\n' counted by gcount is not stored
  }
  if (bytes_read_ > max_bytes_) {
    size_limit_hit_ = true;
    return false;
  }
  if (stored > kMaxLineBytes) {
    *too_long = true;
    stored = 0;
  }
  s->assign(buffer_.data(), stored);
  if (next_line_ == 1 && s->size() >= 3 && s->compare(0, 3, "\xEF\xBB\xBF") == 0) s->erase(0, 3);
  if (!s->empty() && s->back() == '\r') s->pop_back();
  ++next_line_;
  return true;
}

bool CsvRecordReader::PeekFirstLine(std::string* text) {
  if (!have_pending_) {
    if (!ReadLine(&pending_, &pending_too_long_)) return false;
    have_pending_ = true;
  }
  line_too_long_ = pending_too_long_;
  *text = pending_;
  return true;
}

bool CsvRecordReader::Next(std::vector<std::string>* fields) {
  fields->clear();
  unterminated_quote_ = quoted_field_too_long_ = false;
  std::string line;
  if (have_pending_) {
    line = std::move(pending_);
    line_too_long_ = pending_too_long_;
    have_pending_ = false;
  } else if (!ReadLine(&line, &line_too_long_)) {
    return false;
  }
  record_line_ = next_line_ - 1;
  std::string field;
  bool in_quotes = false, field_start = true;
  size_t quoted_bytes = 0;
  size_t i = 0;
  while (true) {
    if (i >= line.size()) {
      if (in_quotes) {
        std::string more;
        bool more_too_long = false;
        if (multiline_quotes_ && ReadLine(&more, &more_too_long) && !more_too_long) {  // field spans lines
          field += '\n';
          line = std::move(more);
          i = 0;
          continue;
        }
        unterminated_quote_ = true;
      }
      break;
    }
    const char c = line[i];
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          in_quotes = false;
        }
      } else {
        field += c;
      }
      if (++quoted_bytes > kMaxQuotedFieldBytes) {
        quoted_field_too_long_ = true;
        break;
      }
    } else if (c == '"' && field_start) {
      in_quotes = true;
      quoted_bytes = 0;
    } else if (c == delimiter_) {
      fields->push_back(std::move(field));
      field.clear();
      field_start = true;
      ++i;
      continue;
    } else {
      field += c;  // a quote inside an unquoted field is a literal (RFC 4180 allows none there)
    }
    field_start = false;
    ++i;
  }
  fields->push_back(std::move(field));
  return true;
}

char DetectDelimiter(const std::string& header_line) {
  int comma = 0, semi = 0, tab = 0;
  bool q = false;
  for (char c : header_line) {
    if (c == '"') q = !q;
    else if (!q && c == ',') ++comma;
    else if (!q && c == ';') ++semi;
    else if (!q && c == '\t') ++tab;
  }
  if (semi > comma && semi >= tab) return ';';
  if (tab > comma && tab > semi) return '\t';
  return ',';
}

bool ParseTimestamp(const std::string& text, double* epoch_s) {
  const std::string s = Trim(text);
  double v;
  if (ParseNumber(s, false, &v) == NumParse::kOk) {
    *epoch_s = v;
    return true;
  }
  return ParseIso(s, epoch_s);
}

std::string FormatTimestamp(double epoch_s) {
  if (!std::isfinite(epoch_s)) return "";
  const long long ms = std::llround(epoch_s * 1000.0);
  long long days = ms / 86400000LL, in_day = ms % 86400000LL;
  if (in_day < 0) in_day += 86400000LL, --days;
  long long y;
  int mo, d;
  CivilFromDays(days, &y, &mo, &d);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%04lld-%02d-%02dT%02lld:%02lld:%02lld.%03lldZ", y, mo, d, in_day / 3600000LL,
                in_day / 60000LL % 60, in_day / 1000LL % 60, in_day % 1000LL);
  return buf;
}

// ---------------------------------------------------------------- reader

namespace {

// The header line: checked to be CSV text, its delimiter detected (or the one
// given), its names trimmed and unique. Leaves `reader` at the first data row.
std::vector<std::string> ReadHeader(CsvRecordReader& reader, const std::string& name, const CsvReadOptions& opts,
                                    char* delimiter) {
  std::string first;
  if (!reader.PeekFirstLine(&first)) {
    if (reader.size_limit_hit()) throw DataError(name, 1, 0, FileTooLarge(opts.max_file_bytes));
    throw DataError(name, 0, 0, "empty file (no header line)");
  }
  if (reader.line_too_long() || first.size() > kMaxLineBytes)
    throw DataError(name, 1, 0, "header line longer than " + std::to_string(kMaxLineBytes) +
                                    " bytes: is this a CSV text file?");
  if (HasControlBytes(first) || !internal::IsValidUtf8(first)) {
    const bool gzip_magic = first.size() >= 2 && first[0] == '\x1f' && first[1] == '\x8b';
    throw DataError(name, 1, 0, std::string("binary data: the header line holds NUL/control bytes or invalid UTF-8 ") +
                                    (gzip_magic ? "(gzip-compressed data: name the file .csv.gz to read it)"
                                                : "(is this a CSV text file?)"));
  }
  if (Trim(first).empty()) throw DataError(name, 1, 0, "empty file or blank header line (expected column names)");
  *delimiter = opts.delimiter ? opts.delimiter : DetectDelimiter(first);
  reader.set_delimiter(*delimiter);

  std::vector<std::string> header;
  reader.Next(&header);
  if (header.size() > kMaxColumns)
    throw DataError(name, 1, 0, "header has " + std::to_string(header.size()) + " columns (limit " +
                                    std::to_string(kMaxColumns) + "): is this a trajectory table?");
  for (auto& h : header) h = Trim(h);
  std::unordered_map<std::string, size_t> first_column;  // linear in the number of columns
  for (size_t j = 0; j < header.size(); ++j) {
    if (header[j].empty()) continue;  // unnamed index columns from pandas
    const auto [it, inserted] = first_column.emplace(header[j], j);
    if (!inserted)
      throw DataError(name, 1, static_cast<int>(j + 1),
                      "duplicated column name " + Quoted(header[j]) + " (columns " + std::to_string(it->second + 1) +
                          " and " + std::to_string(j + 1) + ")");
  }
  return header;
}

// One of our columns bound to a header index, with its unit.
struct BoundColumn {
  const ColumnDef* def;
  int index;
  UnitMap unit;
  bool required;
};

struct ColumnBinding {
  std::vector<BoundColumn> columns;
  size_t timestamp = 0;          // index into columns
  const BoundColumn* typecode = nullptr;
};

// Our columns found in the header: a name given in opts.columns, else the
// exact spelling of an alias, else an alias in any case. @throw DataError for a
// given name not found, or a required column missing.
ColumnBinding BindColumns(const std::vector<std::string>& header, const std::string& name,
                          const CsvReadOptions& opts) {
  const auto find_header = [&](const std::string& want) -> int {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == want) return static_cast<int>(i);
    const std::string lw = Lower(want);
    for (size_t i = 0; i < header.size(); ++i)
      if (Lower(header[i]) == lw) return static_cast<int>(i);
    return -1;
  };
  ColumnBinding b;
  for (const auto& def : Columns()) {
    int idx = -1;
    auto it = opts.columns.find(def.name);
    if (it != opts.columns.end()) {
      idx = find_header(it->second);
      if (idx < 0)
        throw DataError(name, 1, 0,
                        "column " + Quoted(it->second) + " (given for " + def.name + ") not found; " +
                            ColumnsFound(header));
    } else {
      for (const auto& a : def.aliases) {  // exact spelling of any alias first
        for (size_t i = 0; i < header.size() && idx < 0; ++i)
          if (header[i] == a) idx = static_cast<int>(i);
      }
      for (const auto& a : def.aliases) {
        if (idx >= 0) break;
        idx = find_header(a);
      }
    }
    if (idx < 0) continue;
    UnitMap unit = DefaultUnit(def.dim);
    auto u = opts.units.find(def.name);
    if (u != opts.units.end()) LookupUnit(def.dim, u->second, &unit);
    b.columns.push_back({&def, idx, unit, false});
  }
  auto bound_of = [&](const char* n) -> BoundColumn* {
    for (auto& c : b.columns)
      if (std::string(c.def->name) == n) return &c;
    return nullptr;
  };
  std::vector<std::string> missing;
  if (!bound_of("timestamp")) missing.push_back("timestamp");
  if (!bound_of("altitude")) missing.push_back("altitude");
  if (!bound_of("groundspeed") && !bound_of("tas") && !bound_of("cas"))
    missing.push_back("a speed (groundspeed, TAS or CAS)");
  if (!missing.empty())
    throw DataError(name, 1, 0,
                    "missing required column" + std::string(missing.size() > 1 ? "s " : " ") + JoinNames(missing) +
                        "; " + ColumnsFound(header));
  bound_of("timestamp")->required = true;
  bound_of("altitude")->required = true;
  (bound_of("groundspeed") ? bound_of("groundspeed") : bound_of("tas") ? bound_of("tas") : bound_of("cas"))->required = true;
  b.timestamp = static_cast<size_t>(bound_of("timestamp") - b.columns.data());
  b.typecode = bound_of("typecode");
  return b;
}

// The data rows, one at a time, into a RawTrajectory: a row that cannot be
// used is dropped and counted by reason, a cell that cannot be read in an
// optional column is read as missing and counted; mixed aircraft types and
// time going backwards are errors of the file.
class RowReader {
 public:
  RowReader(const std::string& name, const std::vector<std::string>& header, const ColumnBinding& binding,
            char delimiter, RawTrajectory* raw)
      : name_(name), header_(header), b_(binding), decimal_comma_(delimiter == ';'), raw_(*raw),
        values_(binding.columns.size()) {}

  void Read(const std::vector<std::string>& row, int line, const CsvRecordReader& reader) {
    if (reader.line_too_long()) {
      ++n_records_;
      raw_.dropped.Add(DropCode::kLineTooLong, "line too long");
      NoteBad(line, 0, "line longer than " + std::to_string(kMaxLineBytes) + " bytes");
      return;
    }
    if (IsBlank(row)) return;  // blank or trailing empty lines
    ++n_records_;
    if (!Screened(row, line, reader)) return;
    CheckTypecode(row, line);
    if (!ParseCells(row, line)) return;
    Append(row, line);
  }

  // The run's end: an error when no row was usable, and the warnings that count what was dropped.
  void Finish() {
    if (raw_.time_s.empty()) {
      if (n_records_ == 0) throw DataError(name_, 1, 0, "header only: no data rows");
      throw DataError(name_, first_bad_line_, first_bad_col_, "no usable row; first problem: " + first_bad_what_);
    }
    for (const auto& [reason, n] : raw_.bad_cells)
      raw_.warnings.push_back(std::to_string(n) + " cell(s) with " + reason + " read as missing (first on line " +
                              std::to_string(first_line_of_bad_cell_[reason]) + ")");
    for (const auto& [reason, e] : raw_.dropped)
      raw_.warnings.push_back(std::to_string(e.count) + " row(s) dropped: " + reason);
    if (!other_icao24_.empty())
      raw_.warnings.push_back("several icao24 addresses in one file (" + Quoted(raw_.icao24) + ", " +
                              Quoted(other_icao24_) + ", ...): only the rows of " + Quoted(raw_.icao24) +
                              ", the first, are used; give each aircraft its own file to fit the others");
  }

 private:
  static bool IsBlank(const std::vector<std::string>& row) {
    for (const auto& f : row)
      if (!Trim(f).empty()) return false;
    return true;
  }

  void NoteBad(int line, int col, const std::string& what) {
    if (first_bad_line_ != 0) return;
    first_bad_line_ = line;
    first_bad_col_ = col;
    first_bad_what_ = what;
  }

  // A row of text with the header's number of fields; false (dropped) otherwise.
  bool Screened(const std::vector<std::string>& row, int line, const CsvRecordReader& reader) {
    bool has_binary = false;
    for (const auto& f : row)
      if (HasControlBytes(f)) { has_binary = true; break; }
    if (has_binary || reader.unterminated_quote() || reader.quoted_field_too_long()) {
      const std::string reason = has_binary                       ? "binary data"
                                 : reader.quoted_field_too_long() ? "quoted field too long"
                                                                  : "unterminated quote";
      raw_.dropped.Add(DropCode::kMalformedRow, reason);
      NoteBad(line, 0, reason);
      return false;
    }
    if (row.size() != header_.size()) {
      raw_.dropped.Add(DropCode::kWrongFieldCount, "wrong number of fields");
      NoteBad(line, 0,
              "wrong number of fields: " + std::to_string(row.size()) + " instead of " +
                  std::to_string(header_.size()));
      return false;
    }
    return true;
  }

  // Typecode consistency is a property of the file, checked on every row.
  void CheckTypecode(const std::vector<std::string>& row, int line) {
    if (!b_.typecode) return;
    const std::string tc = Trim(row[b_.typecode->index]);
    if (tc.empty()) return;
    if (raw_.typecode.empty()) {
      raw_.typecode = tc;
      typecode_line_ = line;
    } else if (Upper(tc) != Upper(raw_.typecode)) {  // designators are case-insensitive
      throw DataError(name_, line, b_.typecode->index + 1,
                      "mixed aircraft types: typecode " + Quoted(tc) + " here, " + Quoted(raw_.typecode) +
                          " since line " + std::to_string(typecode_line_) + " (one aircraft per file)");
    }
  }

  // The row's cells into values_ (text columns into raw_); false when the row is dropped.
  bool ParseCells(const std::vector<std::string>& row, int line) {
    for (size_t k = 0; k < b_.columns.size(); ++k) {
      const BoundColumn& c = b_.columns[k];
      const std::string& cell = row[c.index];
      const bool ok = c.def->kind == Kind::kText   ? ReadText(c, cell)
                      : c.def->kind == Kind::kTime ? ReadTime(c, cell, line, &values_[k])
                                                   : ReadNumber(c, cell, line, &values_[k]);
      if (!ok) return false;
    }
    return true;
  }

  bool ReadText(const BoundColumn& c, const std::string& cell) {
    const std::string v = Trim(cell);
    std::string& dst = raw_.*(c.def->text_target);
    if (dst.empty()) {
      dst = v;
    } else if (c.def->text_target == &RawTrajectory::icao24 && !v.empty() && Upper(v) != Upper(dst)) {
      // Another aircraft's row (a file of several, or two interleaved): a
      // climb is one aircraft's, so only the first address's rows are used.
      if (other_icao24_.empty()) other_icao24_ = v;
      raw_.dropped.Add(DropCode::kAnotherAircraft, "another aircraft (icao24 other than the file's first)");
      return false;
    }
    return true;
  }

  bool ReadTime(const BoundColumn& c, const std::string& cell, int line, double* value) {
    const std::string s = Trim(cell);
    const int col = c.index + 1;
    double t;
    if (s.empty()) {
      raw_.dropped.Add(DropCode::kMissingTimestamp, "missing timestamp");
      NoteBad(line, col, "missing timestamp");
      return false;
    }
    if (c.unit.epoch_ms ? ParseNumber(s, false, &t) != NumParse::kOk : !ParseTimestamp(s, &t)) {
      raw_.dropped.Add(DropCode::kInvalidTimestamp, "invalid timestamp");
      NoteBad(line, col, "invalid timestamp " + Quoted(s) + " in column " + std::to_string(col) + " (" +
                             header_[c.index] + ")");
      return false;
    }
    *value = c.unit.epoch_ms ? t / 1000.0 : t;
    return true;
  }

  bool ReadNumber(const BoundColumn& c, const std::string& cell, int line, double* value) {
    const std::string label = c.def->name;
    const int col = c.index + 1;
    double v;
    switch (ParseNumber(cell, decimal_comma_, &v)) {
      case NumParse::kOk:
        *value = c.unit.scale * v + c.unit.offset;
        break;
      case NumParse::kMissing:
        *value = trajectory::kMissing;
        break;
      case NumParse::kNonFinite:
        *value = trajectory::kMissing;
        CountBadCell("non-finite " + label, line);
        break;
      case NumParse::kGarbage:
        if (c.required) {
          raw_.dropped.Add(DropCode::kNonNumericCell, "non-numeric " + label);
          NoteBad(line, col, "non-numeric " + label + " " + Quoted(Trim(cell)) + " in column " + std::to_string(col) +
                                 " (" + header_[c.index] + ")");
          return false;
        }
        *value = trajectory::kMissing;
        CountBadCell("non-numeric " + label, line);
        break;
    }
    return true;
  }

  void CountBadCell(const std::string& reason, int line) {
    if (++raw_.bad_cells[reason] == 1) first_line_of_bad_cell_[reason] = line;
  }

  // A parsed row appended in time order; a repeated instant is dropped.
  void Append(const std::vector<std::string>& row, int line) {
    const BoundColumn& ts = b_.columns[b_.timestamp];
    const double t = values_[b_.timestamp];
    if (t < last_time_) {
      std::ostringstream msg;
      msg.precision(15);
      msg << "timestamp goes backwards: " << Quoted(Trim(row[ts.index])) << " is " << (last_time_ - t)
          << " s before the row on line " << last_time_line_ << " (rows must be sorted by time)";
      throw DataError(name_, line, ts.index + 1, msg.str());
    }
    if (t == last_time_) {
      raw_.dropped.Add(DropCode::kDuplicateTimestamp, "duplicate timestamp");
      return;
    }
    last_time_ = t;
    last_time_line_ = line;
    raw_.line.push_back(line);
    for (size_t k = 0; k < b_.columns.size(); ++k)
      if (b_.columns[k].def->target) (raw_.*(b_.columns[k].def->target)).push_back(values_[k]);
  }

  const std::string& name_;
  const std::vector<std::string>& header_;
  const ColumnBinding& b_;
  const bool decimal_comma_;
  RawTrajectory& raw_;
  std::vector<double> values_;
  int n_records_ = 0;
  int first_bad_line_ = 0, first_bad_col_ = 0;
  std::string first_bad_what_;
  int typecode_line_ = 0;
  double last_time_ = -INFINITY;
  int last_time_line_ = 0;
  std::map<std::string, int> first_line_of_bad_cell_;
  std::string other_icao24_;
};

}  // namespace

RawTrajectory ReadTrajectoryCsvFromStream(std::istream& in, const std::string& name, const CsvReadOptions& opts) {
  std::string why;
  if (!opts.Validate(&why)) throw std::invalid_argument("ReadTrajectoryCsv: invalid CsvReadOptions: " + why);
  RawTrajectory raw;
  raw.file = name;
  CsvRecordReader reader(in, ',');
  reader.set_multiline_quotes(false);  // no trajectory cell holds a line break: one row per line
  reader.set_max_bytes(opts.max_file_bytes);
  char delimiter = ',';
  const std::vector<std::string> header = ReadHeader(reader, name, opts, &delimiter);
  const ColumnBinding binding = BindColumns(header, name, opts);
  RowReader rows(name, header, binding, delimiter, &raw);
  std::vector<std::string> row;
  while (reader.Next(&row)) rows.Read(row, reader.line(), reader);
  if (reader.size_limit_hit()) throw DataError(name, reader.line() + 1, 0, FileTooLarge(opts.max_file_bytes));
  rows.Finish();
  return raw;
}

RawTrajectory ReadTrajectoryCsv(const std::string& path, const CsvReadOptions& opts) {
  // Standard input is a stream by nature; a named input must be a regular file
  // within the size limit (a FIFO or a device would never end).
  if (path != kStdinArgument) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw DataError(path, 0, 0, "no such file", ErrorKind::kNoInput);
    if (std::filesystem::is_directory(path, ec))
      throw DataError(path, 0, 0, "is a directory, not a CSV file", ErrorKind::kNoInput);
    CheckRegularFileWithin(path, opts.max_file_bytes);
  }
  InputStream in(path);
  RawTrajectory raw;
  try {
    raw = ReadTrajectoryCsvFromStream(in.stream(), in.name(), opts);
  } catch (const DataError&) {
    in.ThrowIfCorrupt();  // what looked like bad CSV may be damaged gzip data
    throw;
  }
  in.ThrowIfCorrupt();
  return raw;
}

RawTrajectory ReadTrajectoryCsvFromString(const std::string& text, const std::string& name,
                                          const CsvReadOptions& opts) {
  std::istringstream in(text);
  return ReadTrajectoryCsvFromStream(in, name, opts);
}

}  // namespace ste::io
