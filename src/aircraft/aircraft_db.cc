#include "internal/text.h"
#include "ste/aircraft/aircraft_db.h"

#include <algorithm>
#include <cctype>

#include "internal/csv_table.h"
#include "internal/embedded_data.h"
#include "ste/io/errors.h"

namespace ste::aircraft {
namespace {

using internal::Upper;

std::string JoinNames(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

const char* ToString(EngineChoice c) { return c == EngineChoice::kDefault ? "default" : "max-thrust"; }

bool FromString(const std::string& s, EngineChoice* c) {
  if (s == "default") { *c = EngineChoice::kDefault; return true; }
  if (s == "max-thrust") { *c = EngineChoice::kMaxThrust; return true; }
  return false;
}

MassPrior AircraftSpec::mass_prior() const {
  MassPrior p;
  p.mean_kg = 0.5 * (mtow_kg + oew_kg);
  p.sd_kg = 0.5 * (mtow_kg - oew_kg);
  p.lower_kg = oew_kg;
  p.upper_kg = mtow_kg;
  return p;
}

physics::TurbofanThrust AircraftSpec::MakeThrust(physics::ThrustForm form) const {
  return physics::TurbofanThrust(engine, n_engines, cruise_height_m, cruise_mach, form);
}

const AircraftDatabase& AircraftDatabase::Builtin() {
  static const AircraftDatabase db = FromText(std::string(internal::EmbeddedFile("aircraft.csv")),
                                              std::string(internal::EmbeddedFile("engines.csv")));
  return db;
}

AircraftDatabase AircraftDatabase::FromFiles(const std::string& aircraft_csv, const std::string& engines_csv) {
  return FromTables(internal::ReadCsvTable(aircraft_csv), internal::ReadCsvTable(engines_csv));
}

AircraftDatabase AircraftDatabase::FromText(const std::string& aircraft_csv, const std::string& engines_csv,
                                            const std::string& aircraft_name, const std::string& engines_name) {
  return FromTables(internal::ParseCsvTable(aircraft_csv, aircraft_name),
                    internal::ParseCsvTable(engines_csv, engines_name));
}

AircraftDatabase AircraftDatabase::FromTables(const internal::CsvTable& a, const internal::CsvTable& e) {
  AircraftDatabase db;
  db.AddEngines(e);
  db.AddAircraft(a);
  return db;
}

AircraftDatabase AircraftDatabase::WithFiles(const std::string& aircraft_csv, const std::string& engines_csv) const {
  AircraftDatabase db = *this;
  // Engines first: a user's type may name a user's engine.
  if (!engines_csv.empty()) db.AddEngines(internal::ReadCsvTable(engines_csv));
  if (!aircraft_csv.empty()) db.AddAircraft(internal::ReadCsvTable(aircraft_csv));
  return db;
}

AircraftDatabase AircraftDatabase::WithText(const std::string& aircraft_csv, const std::string& engines_csv,
                                            const std::string& aircraft_name, const std::string& engines_name) const {
  AircraftDatabase db = *this;
  if (!engines_csv.empty()) db.AddEngines(internal::ParseCsvTable(engines_csv, engines_name));
  if (!aircraft_csv.empty()) db.AddAircraft(internal::ParseCsvTable(aircraft_csv, aircraft_name));
  return db;
}

namespace {

// Optional columns: a missing column reads as empty cells.
std::string OptionalCell(const internal::CsvTable& t, size_t row, const std::string& col) {
  return t.HasColumn(col) ? t.Cell(row, col) : std::string();
}
double OptionalNumber(const internal::CsvTable& t, size_t row, const std::string& col, double fallback) {
  return t.HasColumn(col) ? t.Number(row, col, fallback) : fallback;
}
[[noreturn]] void BadCell(const internal::CsvTable& t, size_t row, const std::string& col, const std::string& what) {
  throw io::DataError(t.name, t.lines[row], t.Column(col) + 1, what);
}

}  // namespace

void AircraftDatabase::AddEngines(const internal::CsvTable& e) {
  for (const char* col : {"name", "bpr", "max_thrust_N"}) e.Column(col);  // required: throws naming the file
  for (size_t i = 0; i < e.rows.size(); ++i) {
    physics::EngineSpec s;
    s.name = e.Cell(i, "name");
    if (s.name.empty()) BadCell(e, i, "name", "engine without a name");
    s.bpr = e.Number(i, "bpr", 0.0);
    s.max_thrust_N = e.Number(i, "max_thrust_N", 0.0);
    s.cruise_thrust_N = OptionalNumber(e, i, "cruise_thrust_N", 0.0);
    s.cruise_mach = OptionalNumber(e, i, "cruise_mach", 0.0);
    s.fuel_flow_climb_kg_s = OptionalNumber(e, i, "ff_co_kg_s", 0.0);
    if (!(s.bpr > 0)) BadCell(e, i, "bpr", "engine '" + s.name + "' needs a positive bpr");
    if (!(s.max_thrust_N > 0)) BadCell(e, i, "max_thrust_N", "engine '" + s.name + "' needs a positive max_thrust_N");
    if (!engines_.count(s.name)) engine_order_.push_back(s.name);
    engines_[s.name] = s;
  }
}

void AircraftDatabase::AddAircraft(const internal::CsvTable& a) {
  for (const char* col : {"typecode", "wing_area_m2", "aspect_ratio", "mtow_kg", "oew_kg", "n_engines",
                          "engine_default"})
    a.Column(col);  // required: throws naming the file
  for (size_t i = 0; i < a.rows.size(); ++i) {
    AircraftSpec s;
    s.typecode = Upper(a.Cell(i, "typecode"));
    if (s.typecode.empty()) BadCell(a, i, "typecode", "aircraft row without a typecode");
    s.name = OptionalCell(a, i, "name");
    s.wing_area_m2 = a.Number(i, "wing_area_m2", 0.0);
    s.wing_span_m = OptionalNumber(a, i, "wing_span_m", 0.0);
    s.aspect_ratio = a.Number(i, "aspect_ratio", 0.0);
    s.mtow_kg = a.Number(i, "mtow_kg", 0.0);
    s.oew_kg = a.Number(i, "oew_kg", 0.0);
    s.mlw_kg = OptionalNumber(a, i, "mlw_kg", 0.0);
    s.max_fuel_kg = OptionalNumber(a, i, "max_fuel_kg", 0.0);
    const double n_engines = a.Number(i, "n_engines", 0.0);
    s.n_engines = static_cast<int>(n_engines);
    s.engine_default = a.Cell(i, "engine_default");
    s.engine_max_thrust = OptionalCell(a, i, "engine_max_thrust");
    if (s.engine_max_thrust.empty()) s.engine_max_thrust = s.engine_default;
    s.cruise_height_m = OptionalNumber(a, i, "cruise_height_m", 11000.0);
    s.cruise_mach = OptionalNumber(a, i, "cruise_mach", 0.0);
    s.mmo = OptionalNumber(a, i, "mmo", 0.0);
    s.vmo_kt = OptionalNumber(a, i, "vmo_kt", 0.0);
    s.flap_type = OptionalCell(a, i, "flap_type");
    s.in_paper_2018 = OptionalCell(a, i, "in_paper_2018") == "yes";
    s.openap_cd0 = OptionalNumber(a, i, "openap_cd0", 0.0);
    s.openap_k = OptionalNumber(a, i, "openap_k", 0.0);
    s.openap_e = OptionalNumber(a, i, "openap_e", 0.0);
    const std::string type = "type '" + s.typecode + "'";
    if (!(s.wing_area_m2 > 0)) BadCell(a, i, "wing_area_m2", type + " needs a positive wing_area_m2");
    if (!(s.aspect_ratio > 0)) BadCell(a, i, "aspect_ratio", type + " needs a positive aspect_ratio");
    if (!(s.oew_kg > 0)) BadCell(a, i, "oew_kg", type + " needs a positive oew_kg");
    if (!(s.mtow_kg > s.oew_kg)) BadCell(a, i, "mtow_kg", type + " needs mtow_kg above oew_kg");
    if (!(n_engines >= 1) || n_engines != s.n_engines)
      BadCell(a, i, "n_engines", type + " needs a whole number of engines, at least 1");
    if (!engines_.count(s.engine_default))
      BadCell(a, i, "engine_default", type + " names unknown engine '" + s.engine_default + "'");
    if (!engines_.count(s.engine_max_thrust))
      BadCell(a, i, "engine_max_thrust", type + " names unknown engine '" + s.engine_max_thrust + "'");
    s.engine = engines_.at(s.engine_default);
    aircraft_[s.typecode] = s;
  }
}

bool AircraftDatabase::Has(const std::string& typecode) const { return aircraft_.count(Upper(typecode)) > 0; }

std::vector<std::string> AircraftDatabase::Typecodes() const {
  std::vector<std::string> v;
  for (const auto& kv : aircraft_) v.push_back(kv.first);
  return v;
}

const physics::EngineSpec& AircraftDatabase::Engine(const std::string& name) const {
  if (auto it = engines_.find(name); it != engines_.end()) return it->second;
  // OpenAP resolves engine names by prefix (first row whose name starts with it).
  const std::string want = Upper(name);
  for (const auto& n : engine_order_)
    if (Upper(n).rfind(want, 0) == 0) return engines_.at(n);
  throw UnknownAircraftError("unknown engine '" + name + "'; known engines: " + JoinNames(engine_order_));
}

AircraftSpec AircraftDatabase::Find(const std::string& typecode, EngineChoice choice) const {
  auto it = aircraft_.find(Upper(typecode));
  if (it == aircraft_.end())
    throw UnknownAircraftError("unknown aircraft type '" + typecode + "'; known types: " + JoinNames(Typecodes()));
  AircraftSpec s = it->second;
  s.engine_choice = choice;
  s.engine = engines_.at(choice == EngineChoice::kDefault ? s.engine_default : s.engine_max_thrust);
  return s;
}

AircraftSpec AircraftDatabase::FindWithEngine(const std::string& typecode, const std::string& engine_name) const {
  AircraftSpec s = Find(typecode);
  s.engine = Engine(engine_name);
  return s;
}

}  // namespace ste::aircraft
