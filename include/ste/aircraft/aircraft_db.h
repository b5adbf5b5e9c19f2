// Aircraft and engine facts per ICAO type designator, with the mass prior the
// STE model uses. The tables (data/aircraft.csv, data/engines.csv) are compiled
// into the library; other tables can be loaded from files.
//
//   const auto& db = ste::aircraft::AircraftDatabase::Builtin();
//   ste::aircraft::AircraftSpec b744 = db.Find("B744");   // throws if unknown
//   auto thrust = b744.MakeThrust(ste::physics::ThrustForm::kSmooth);
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ste/physics/thrust.h"

namespace ste::internal {
struct CsvTable;
}

namespace ste::aircraft {

// Which engine of a type to use: OpenAP's default engine, or the option with the
// highest rated thrust (what Sun et al. 2018 used: "we selected the one with the
// highest thrust").
enum class EngineChoice { kDefault, kMaxThrust };
const char* ToString(EngineChoice c);
bool FromString(const std::string& s, EngineChoice* c);

// Mass prior of the STE model: Normal(mu, sigma) truncated to [OEW, MTOW] with
// mu = (MTOW + OEW) / 2 and sigma = (MTOW - OEW) / 2; for the B744 this gives
// 289 600 +- 107 200 kg, the paper's Table VI.
struct MassPrior {
  double mean_kg = 0, sd_kg = 0, lower_kg = 0, upper_kg = 0;
};

struct AircraftSpec {
  std::string typecode, name;
  double wing_area_m2 = 0, wing_span_m = 0, aspect_ratio = 0;
  double mtow_kg = 0, oew_kg = 0, mlw_kg = 0, max_fuel_kg = 0;
  int n_engines = 0;
  double cruise_height_m = 0, cruise_mach = 0, mmo = 0, vmo_kt = 0;
  std::string flap_type;
  bool in_paper_2018 = false;
  double openap_cd0 = 0, openap_k = 0, openap_e = 0;  // reference only, never used by the fit
  std::string engine_default, engine_max_thrust;      // names of the two engine choices
  physics::EngineSpec engine;                          // the engine selected
  EngineChoice engine_choice = EngineChoice::kDefault;

  MassPrior mass_prior() const;
  physics::TurbofanThrust MakeThrust(physics::ThrustForm form) const;
};

class UnknownAircraftError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class AircraftDatabase {
 public:
  // The tables compiled into the library.
  static const AircraftDatabase& Builtin();
  // Tables from files (same columns as data/aircraft.csv and data/engines.csv).
  // @throw io::DataError naming file and line on malformed rows.
  static AircraftDatabase FromFiles(const std::string& aircraft_csv, const std::string& engines_csv);
  static AircraftDatabase FromText(const std::string& aircraft_csv, const std::string& engines_csv,
                                   const std::string& aircraft_name = "aircraft.csv",
                                   const std::string& engines_name = "engines.csv");

  // This table with a user's rows laid over it: an engine (or type) of the same
  // name (typecode, case-insensitive) replaces the one here, others are added.
  // The files have the columns of data/engines.csv and data/aircraft.csv; of
  // those, name, bpr, max_thrust_N (engines) and typecode, wing_area_m2,
  // aspect_ratio, mtow_kg, oew_kg, n_engines, engine_default (aircraft) are
  // required, the others may be missing or empty (engine_max_thrust: the
  // default engine). A type may name an engine of either table. Either path
  // may be empty (nothing to add).
  // @throw io::DataError naming file, line and column of a bad row (exit code
  //        ErrorKind::kData; ErrorKind::kNoInput for a file that cannot be read).
  AircraftDatabase WithFiles(const std::string& aircraft_csv, const std::string& engines_csv) const;
  AircraftDatabase WithText(const std::string& aircraft_csv, const std::string& engines_csv,
                            const std::string& aircraft_name = "aircraft.csv",
                            const std::string& engines_name = "engines.csv") const;

  // Case-insensitive look-up of a type designator, with the chosen engine, or the
  // engine named `engine_name` (exact, else first whose name starts with it).
  // @throw UnknownAircraftError listing the known types / engines.
  AircraftSpec Find(const std::string& typecode, EngineChoice choice = EngineChoice::kDefault) const;
  AircraftSpec FindWithEngine(const std::string& typecode, const std::string& engine_name) const;
  bool Has(const std::string& typecode) const;
  std::vector<std::string> Typecodes() const;  // sorted
  const physics::EngineSpec& Engine(const std::string& name) const;

 private:
  static AircraftDatabase FromTables(const internal::CsvTable& aircraft, const internal::CsvTable& engines);
  void AddEngines(const internal::CsvTable& engines);
  void AddAircraft(const internal::CsvTable& aircraft);
  std::map<std::string, AircraftSpec> aircraft_;  // key: upper-case typecode
  std::map<std::string, physics::EngineSpec> engines_;
  std::vector<std::string> engine_order_;  // file order, for prefix matching as OpenAP does
};

}  // namespace ste::aircraft
