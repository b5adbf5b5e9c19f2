// Fitted drag polars next to the published ones: the paper's Table VIII (C_D0
// per phase, k, e; Sun et al. 2018) and OpenAP's clean polar (C_D0, k, e).
// Differences are fitted - reference, also in units of the fitted sd, so that a
// reader sees at once which departures the data can resolve. Both references
// are compiled into the library.
//
//   std::vector<fit::PolarComparison> c = fit::ComparePolars(phase_rows, fit::PolarReferences::Builtin());
//   std::string md = fit::PolarComparisonMarkdown(c);   // drag_polar_report.md
//   std::string csv = fit::PolarComparisonCsv(c);       // drag_polar_comparison.csv
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/fit/phase_table.h"

namespace ste::fit {

// The configurations of Table VIII, in its column order.
enum Phase : int { kClean, kTaxi, kTakeoff, kInitialClimb, kApproach, kLanding, kPhaseCount };
const char* PhaseKey(Phase p);   // "clean", "taxi", "takeoff", "initial_climb", "approach", "landing"
const char* PhaseName(Phase p);  // "clean", "taxi", "take-off", "initial climb", "approach", "landing"
double PhaseCd0(const PhaseRow& row, Phase p);

// Published values for one type; NaN where a source has none.
struct PolarReference {
  std::string typecode;
  std::array<double, kPhaseCount> paper_cd0{NAN, NAN, NAN, NAN, NAN, NAN};
  double paper_k = NAN, paper_e = NAN;
  double openap_cd0 = NAN, openap_k = NAN, openap_e = NAN;
};

class PolarReferences {
 public:
  // Table VIII as compiled into the library, OpenAP's polar from
  // aircraft::AircraftDatabase::Builtin().
  static const PolarReferences& Builtin();
  // `paper_csv`: the columns of data/reference/paper_table_viii.csv (typecode,
  // cd0_clean, cd0_taxi, cd0_takeoff, cd0_initial_climb, cd0_approach,
  // cd0_landing, k, e; others ignored). OpenAP values of 0 mean "none".
  // @throw io::DataError naming `paper_name`, line and column on a missing
  // column, a non-numeric cell or a repeated type.
  static PolarReferences FromText(const std::string& paper_csv, const aircraft::AircraftDatabase& db,
                                  const std::string& paper_name = "paper_table_viii.csv");

  // Case-insensitive; a reference with only NaN values for an unknown type.
  PolarReference Find(const std::string& typecode) const;

 private:
  std::map<std::string, PolarReference> by_type_;  // key: upper-case typecode
};

// Flag thresholds of the report.
inline constexpr double kFlagSd = 2.0;        // |fitted - reference| > kFlagSd fitted sd
inline constexpr int kFewFlights = 3;         // fewer flights than this: "few flights"

// One fitted quantity against one reference value.
struct Difference {
  double fitted = NAN, fitted_sd = NAN, reference = NAN;
  double diff = NAN;     // fitted - reference; NaN without a reference
  double diff_sd = NAN;  // diff / fitted_sd; NaN without a reference or a positive finite sd
  bool has_reference() const { return std::isfinite(reference); }
  bool beyond_flag_sd() const { return std::isfinite(diff_sd) && std::fabs(diff_sd) > kFlagSd; }
};
Difference MakeDifference(double fitted, double fitted_sd, double reference);

struct PolarComparison {
  std::string typecode;
  EstimateSource source = EstimateSource::kMap;
  int n_flights = 0;
  std::array<Difference, kPhaseCount> paper_cd0;  // every phase carries the clean C_D0's sd
  Difference paper_k, paper_e;
  Difference openap_cd0, openap_k, openap_e;  // clean configuration only
  bool few_flights() const { return n_flights < kFewFlights; }
};

PolarComparison ComparePolar(const PhaseRow& row, const PolarReference& ref);
std::vector<PolarComparison> ComparePolars(const std::vector<PhaseRow>& rows, const PolarReferences& refs);

// drag_polar_report.md: an explanation, a table of clean C_D0, k, e against the
// paper and OpenAP, a table of the phases against the paper; "—" where a
// reference is missing; a flag column (|diff| > 2 sd, "few flights").
std::string PolarComparisonMarkdown(const std::vector<PolarComparison>& rows);

// drag_polar_comparison.csv, one row per type, quantity and reference:
//   typecode, n_flights, source, quantity (cd0_clean, cd0_taxi, cd0_takeoff,
//   cd0_initial_climb, cd0_approach, cd0_landing, k, e), reference (paper or
//   openap; OpenAP for cd0_clean, k, e only), fitted, fitted_sd,
//   reference_value, diff, diff_sd, beyond_2sd (0/1), few_flights (0/1).
// Cells without a value are empty.
std::string PolarComparisonCsv(const std::vector<PolarComparison>& rows);

}  // namespace ste::fit
