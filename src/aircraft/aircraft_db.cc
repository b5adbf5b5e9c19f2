#include "ste/internal/text.h"
#include "ste/aircraft/aircraft_db.h"

#include <algorithm>
#include <cctype>

#include "ste/internal/csv_table.h"
#include "ste/internal/embedded_data.h"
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
  for (size_t i = 0; i < e.rows.size(); ++i) {
    physics::EngineSpec s;
    s.name = e.Cell(i, "name");
    s.bpr = e.Number(i, "bpr", 0.0);
    s.max_thrust_N = e.Number(i, "max_thrust_N", 0.0);
    s.cruise_thrust_N = e.Number(i, "cruise_thrust_N", 0.0);
    s.cruise_mach = e.Number(i, "cruise_mach", 0.0);
    s.fuel_flow_climb_kg_s = e.Number(i, "ff_co_kg_s", 0.0);
    if (s.max_thrust_N <= 0 || s.bpr <= 0)
      throw io::DataError(e.name, e.lines[i], 0, "engine '" + s.name + "' needs positive max_thrust_N and bpr");
    db.engines_[s.name] = s;
    db.engine_order_.push_back(s.name);
  }
  for (size_t i = 0; i < a.rows.size(); ++i) {
    AircraftSpec s;
    s.typecode = Upper(a.Cell(i, "typecode"));
    s.name = a.Cell(i, "name");
    s.wing_area_m2 = a.Number(i, "wing_area_m2", 0.0);
    s.wing_span_m = a.Number(i, "wing_span_m", 0.0);
    s.aspect_ratio = a.Number(i, "aspect_ratio", 0.0);
    s.mtow_kg = a.Number(i, "mtow_kg", 0.0);
    s.oew_kg = a.Number(i, "oew_kg", 0.0);
    s.mlw_kg = a.Number(i, "mlw_kg", 0.0);
    s.max_fuel_kg = a.Number(i, "max_fuel_kg", 0.0);
    s.n_engines = static_cast<int>(a.Number(i, "n_engines", 0.0));
    s.engine_default = a.Cell(i, "engine_default");
    s.engine_max_thrust = a.Cell(i, "engine_max_thrust");
    s.cruise_height_m = a.Number(i, "cruise_height_m", 11000.0);
    s.cruise_mach = a.Number(i, "cruise_mach", 0.0);
    s.mmo = a.Number(i, "mmo", 0.0);
    s.vmo_kt = a.Number(i, "vmo_kt", 0.0);
    s.flap_type = a.Cell(i, "flap_type");
    s.in_paper_2018 = a.Cell(i, "in_paper_2018") == "yes";
    s.openap_cd0 = a.Number(i, "openap_cd0", 0.0);
    s.openap_k = a.Number(i, "openap_k", 0.0);
    s.openap_e = a.Number(i, "openap_e", 0.0);
    if (s.wing_area_m2 <= 0 || s.aspect_ratio <= 0 || s.mtow_kg <= s.oew_kg || s.oew_kg <= 0 ||
        s.n_engines <= 0)
      throw io::DataError(a.name, a.lines[i], 0,
                          "type '" + s.typecode + "' needs positive wing area, aspect ratio, engines and OEW < MTOW");
    for (const auto* name : {&s.engine_default, &s.engine_max_thrust})
      if (!db.engines_.count(*name))
        throw io::DataError(a.name, a.lines[i], 0, "type '" + s.typecode + "' names unknown engine '" + *name + "'");
    s.engine = db.engines_.at(s.engine_default);
    db.aircraft_[s.typecode] = s;
  }
  return db;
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
