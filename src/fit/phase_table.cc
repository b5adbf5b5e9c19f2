#include "ste/fit/phase_table.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

#include "internal/json_output.h"
#include "internal/text.h"
#include "ste/physics/constants.h"

namespace ste::fit {
namespace {

// A CSV cell: quoted when it holds a delimiter, a quote or a line break.
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

double GearDragIncrement(const aircraft::AircraftSpec& ac, double k_uc) {
  const double wing_loading = ac.mtow_kg * physics::kG0_mps2 / ac.wing_area_m2;
  return wing_loading * k_uc * std::pow(ac.mtow_kg, -0.215);
}

const char* ToString(EstimateSource source) {
  switch (source) {
    case EstimateSource::kPosterior: return "posterior";
    case EstimateSource::kMap: return "map";
    case EstimateSource::kFailed: return "failed";
  }
  return "failed";
}

PhaseRow MakePhaseRow(const aircraft::AircraftSpec& ac, double cd0, double cd0_sd, double k, double k_sd, double e,
                      double e_sd, int n_flights, const PhaseIncrements& inc, EstimateSource source) {
  PhaseRow r;
  r.typecode = ac.typecode;
  r.n_flights = n_flights;
  r.source = source;
  r.gear_taxi = GearDragIncrement(ac, inc.kuc_taxi);
  r.gear_to = GearDragIncrement(ac, inc.kuc_takeoff);
  r.gear_ld = GearDragIncrement(ac, inc.kuc_landing);
  r.cd0_clean = cd0;
  r.cd0_taxi = cd0 + r.gear_taxi;                        // gear down, flaps up
  r.cd0_to = cd0 + inc.flap_takeoff + r.gear_to;         // gear down, take-off flaps
  r.cd0_ic = cd0 + inc.flap_initial_climb;               // gear up
  r.cd0_ap = cd0 + inc.flap_approach;                    // gear up
  r.cd0_ld = cd0 + inc.flap_landing + r.gear_ld;         // gear down, full flaps
  r.cd0_sd = cd0_sd;
  r.k = k;
  r.k_sd = k_sd;
  r.e = e;
  r.e_sd = e_sd;
  return r;
}

std::string PhaseTableCsv(const std::vector<PhaseRow>& rows) {
  std::string s =
      "typecode,n_flights,source,cd0_clean,cd0_taxi,cd0_to,cd0_ic,cd0_ap,cd0_ld,k,e,cd0_sd,k_sd,e_sd,"
      "dcd0_gear_taxi,dcd0_gear_to,dcd0_gear_ld,warning\n";
  // A value that is not finite (a failed fit's row) is an empty cell.
  auto cell = [](double v, const char* fmt) {
    if (!std::isfinite(v)) return std::string(",");
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return std::string(buf) + ",";
  };
  for (const auto& r : rows) {
    s += CsvField(r.typecode) + "," + std::to_string(r.n_flights) + "," + CsvField(ToString(r.source)) + ",";
    for (double v : {r.cd0_clean, r.cd0_taxi, r.cd0_to, r.cd0_ic, r.cd0_ap, r.cd0_ld, r.k}) s += cell(v, "%.5f");
    s += cell(r.e, "%.4f") + cell(r.cd0_sd, "%.5f") + cell(r.k_sd, "%.5f") + cell(r.e_sd, "%.4f");
    for (double v : {r.gear_taxi, r.gear_to, r.gear_ld}) s += cell(v, "%.5f");
    s += CsvField(r.warning) + "\n";
  }
  return internal::ToValidUtf8(s);
}

std::string PhaseTableJson(const std::vector<PhaseRow>& rows) {
  nlohmann::json list = nlohmann::json::array();
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  for (const auto& r : rows)
    list.push_back({{"typecode", r.typecode}, {"n_flights", r.n_flights}, {"source", ToString(r.source)},
                 {"cd0", {{"clean", num(r.cd0_clean)}, {"taxi", num(r.cd0_taxi)}, {"takeoff", num(r.cd0_to)},
                          {"initial_climb", num(r.cd0_ic)}, {"approach", num(r.cd0_ap)}, {"landing", num(r.cd0_ld)}}},
                 {"cd0_sd", num(r.cd0_sd)}, {"k", num(r.k)}, {"k_sd", num(r.k_sd)}, {"e", num(r.e)},
                 {"e_sd", num(r.e_sd)},
                 {"gear_dcd0", {{"taxi", r.gear_taxi}, {"takeoff", r.gear_to}, {"landing", r.gear_ld}}},
                    {"warning", r.warning}});
  nlohmann::json j;
  j["rows"] = list;
  return internal::VersionedJson(j, 2);
}

}  // namespace ste::fit
