#include "ste/aircraft/thrust_calibration.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "internal/csv_table.h"
#include "internal/embedded_data.h"
#include "internal/text.h"
#include "ste/io/errors.h"

namespace ste::aircraft {
namespace {

[[noreturn]] void BadCell(const internal::CsvTable& t, size_t row, const std::string& col, const std::string& what) {
  throw io::DataError(t.name, t.lines[row], t.Column(col) + 1, what);
}

std::string Optional(const internal::CsvTable& t, size_t row, const std::string& col) {
  return t.HasColumn(col) ? t.Cell(row, col) : std::string();
}

}  // namespace

model::ThrustLevel ThrustCalibration::Level() const {
  model::ThrustLevel f;
  f.mean = factor;
  f.log_sd = log_sd;
  return f;
}

const std::vector<std::string>& ThrustCalibrationColumns() {
  static const std::vector<std::string> cols = {"engine",           "factor",        "log_sd",    "flights",
                                                "types",            "altitude_band_ft", "speed_band_kt",
                                                "data_date",        "method",        "source"};
  return cols;
}

ThrustCalibrationTable ThrustCalibrationTable::FromFile(const std::string& path) {
  ThrustCalibrationTable t = FromTable(internal::ReadCsvTable(path));
  t.name_ = path;
  return t;
}

ThrustCalibrationTable ThrustCalibrationTable::FromText(const std::string& text, const std::string& name) {
  ThrustCalibrationTable t = FromTable(internal::ParseCsvTable(text, name));
  t.name_ = name;
  return t;
}

const ThrustCalibrationTable& ThrustCalibrationTable::Builtin() {
  static const ThrustCalibrationTable t =
      FromText(std::string(internal::EmbeddedFile("thrust_calibration.csv")), "data/thrust_calibration.csv");
  return t;
}

const ThrustCalibration* ThrustCalibrationTable::Find(const std::string& engine) const {
  const std::string want = internal::Lower(engine);
  const ThrustCalibration* fallback = nullptr;
  for (const ThrustCalibration& r : records_) {
    if (r.is_default()) fallback = &r;
    else if (internal::Lower(r.engine) == want) return &r;
  }
  return fallback;
}

ThrustCalibrationTable ThrustCalibrationTable::FromTable(const internal::CsvTable& t) {
  for (const char* col : {"engine", "factor", "log_sd"}) t.Column(col);  // required: throws naming the file
  ThrustCalibrationTable out;
  std::vector<ThrustCalibration>& rows = out.records_;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    ThrustCalibration r;
    r.line = t.lines[i];
    r.engine = internal::Trim(t.Cell(i, "engine"));
    if (r.engine.empty()) BadCell(t, i, "engine", "empty engine name (use * for the default row)");
    for (const ThrustCalibration& other : rows)
      if (internal::Lower(other.engine) == internal::Lower(r.engine))
        BadCell(t, i, "engine", "engine '" + r.engine + "' repeats line " + std::to_string(other.line));
    r.factor = t.Number(i, "factor", NAN);
    if (!(r.factor >= 0.5 && r.factor <= 2.0)) BadCell(t, i, "factor", "factor must be a number in [0.5, 2]");
    r.log_sd = t.Number(i, "log_sd", NAN);
    if (!(r.log_sd >= 0 && r.log_sd <= 1)) BadCell(t, i, "log_sd", "log_sd must be a number in [0, 1]");
    if (t.HasColumn("flights")) {
      const double n = t.Number(i, "flights", 0);
      if (!(n >= 0 && n == std::floor(n) && n < 1e9)) BadCell(t, i, "flights", "flights must be a count >= 0");
      r.flights = static_cast<int>(n);
    }
    r.types = Optional(t, i, "types");
    r.altitude_band_ft = Optional(t, i, "altitude_band_ft");
    r.speed_band_kt = Optional(t, i, "speed_band_kt");
    r.data_date = Optional(t, i, "data_date");
    r.method = Optional(t, i, "method");
    r.source = Optional(t, i, "source");
    rows.push_back(r);
  }
  return out;
}

std::string ThrustCalibrationCsv(const std::vector<ThrustCalibration>& records) {
  auto field = [](const std::string& text) {
    if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
    std::string q = "\"";
    for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  std::ostringstream o;
  const auto& cols = ThrustCalibrationColumns();
  for (size_t i = 0; i < cols.size(); ++i) o << (i ? "," : "") << cols[i];
  o << "\n";
  char num[64];
  for (const ThrustCalibration& r : records) {
    o << field(r.engine);
    std::snprintf(num, sizeof num, ",%.4f,%.4f,%d", r.factor, r.log_sd, r.flights);
    o << num;
    for (const std::string* f : {&r.types, &r.altitude_band_ft, &r.speed_band_kt, &r.data_date, &r.method, &r.source})
      o << ',' << field(*f);
    o << "\n";
  }
  return o.str();
}

}  // namespace ste::aircraft
