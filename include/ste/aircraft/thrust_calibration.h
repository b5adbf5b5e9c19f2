// Calibrated thrust levels: how far the maximum-climb thrust of real aircraft
// lies above the Bartel-Young model (physics/thrust.h), per engine, with the
// evidence behind each figure. The shipped table (data/thrust_calibration.csv)
// is compiled into the library; its rows and their provenance are documented
// in data/README.md and docs/model.md ("Thrust level").
//
//   const auto& table = aircraft::ThrustCalibrationTable::Builtin();
//   const aircraft::ThrustCalibration* c = table.Find("CFM56-5B4");  // or the "*" row
//   opts.thrust_level = c->Level();
#pragma once

#include <string>
#include <vector>

#include "ste/model/model_options.h"

namespace ste::internal {
struct CsvTable;
}

namespace ste::aircraft {

// One calibration record: T = factor T_max for `engine`, with log f ~
// Normal(log factor, log_sd). engine "*" is the default for engines without a
// row of their own.
struct ThrustCalibration {
  std::string engine;
  double factor = 1.0;
  double log_sd = 0.0;
  int flights = 0;                // flights with a known mass behind the factor (0: none, a transferred prior)
  std::string types;              // aircraft types of those flights ("A320")
  std::string altitude_band_ft;   // "3000-10000"
  std::string speed_band_kt;      // CAS band, "250-300"
  std::string data_date;          // date(s) of the data
  std::string method;             // how the factor was obtained
  std::string source;             // where the data come from
  int line = 0;                   // line in the table it was read from

  model::ThrustLevel Level() const;
  bool is_default() const { return engine == "*"; }
};

class ThrustCalibrationTable {
 public:
  // The table compiled from data/thrust_calibration.csv.
  static const ThrustCalibrationTable& Builtin();
  // @throw io::DataError naming the file, line and column of a bad cell;
  //        io::InputError (via the CSV reader) when the file cannot be read.
  static ThrustCalibrationTable FromFile(const std::string& path);
  static ThrustCalibrationTable FromText(const std::string& text, const std::string& name);

  // The engine's row, else the "*" row, else null. Engine names compare
  // case-insensitively.
  const ThrustCalibration* Find(const std::string& engine) const;
  const std::vector<ThrustCalibration>& records() const { return records_; }
  const std::string& name() const { return name_; }

 private:
  static ThrustCalibrationTable FromTable(const internal::CsvTable& t);
  std::string name_;
  std::vector<ThrustCalibration> records_;
};

// The columns of data/thrust_calibration.csv, in order.
const std::vector<std::string>& ThrustCalibrationColumns();
// One record as a CSV row in those columns (with the header when `header`).
std::string ThrustCalibrationCsv(const std::vector<ThrustCalibration>& records);

}  // namespace ste::aircraft
