#include "ste/fit/polar_comparison.h"

#include <cstdio>

#include "internal/csv_table.h"
#include "internal/embedded_data.h"
#include "internal/text.h"
#include "ste/io/errors.h"

namespace ste::fit {
namespace {

const char* const kPaperColumns[kPhaseCount] = {"cd0_clean",         "cd0_taxi",     "cd0_takeoff",
                                                "cd0_initial_climb", "cd0_approach", "cd0_landing"};

// OpenAP's columns hold 0 when a type has no polar (AircraftSpec's default).
double PositiveOrNan(double v) { return v > 0 ? v : NAN; }

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

const char* const kDash = "—";

// "+2.6 sd"; a multiple that rounds to zero prints without a sign.
std::string SdMultiple(double v) {
  const std::string s = Format("%+.1f", v);
  return (s == "-0.0" || s == "+0.0" ? "0.0" : s) + " sd";
}

// "0.0190 ± 0.0010"; the sd is left out when there is none.
std::string FittedCell(const Difference& d, const char* fmt) {
  if (!std::isfinite(d.fitted)) return kDash;
  std::string s = Format(fmt, d.fitted);
  if (std::isfinite(d.fitted_sd)) s += " ± " + Format(fmt, d.fitted_sd);
  return s;
}

// "0.0230 (-0.0040; -4.0 sd)"; "—" without a reference.
std::string ReferenceCell(const Difference& d, const char* fmt, const char* diff_fmt) {
  if (!d.has_reference()) return kDash;
  if (!std::isfinite(d.diff)) return Format(fmt, d.reference);  // nothing fitted to compare
  std::string s = Format(fmt, d.reference) + " (" + Format(diff_fmt, d.diff);
  if (std::isfinite(d.diff_sd)) s += "; " + SdMultiple(d.diff_sd);
  return s + ")";
}

void AddFlag(std::string* flags, const std::string& what, const Difference& d) {
  if (!d.beyond_flag_sd()) return;
  if (!flags->empty()) *flags += "; ";
  *flags += what + " " + SdMultiple(d.diff_sd);
}

std::string FinishFlags(std::string flags, const PolarComparison& c) {
  if (c.source == EstimateSource::kFailed) flags = std::string("fit failed: no polar") + (flags.empty() ? "" : "; ") + flags;
  if (c.few_flights()) flags += std::string(flags.empty() ? "" : "; ") + "few flights";
  return flags;
}

std::string CsvNumber(double v, const char* fmt) { return std::isfinite(v) ? Format(fmt, v) : std::string(); }

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

}  // namespace

const char* PhaseKey(Phase p) {
  static const char* const keys[kPhaseCount] = {"clean", "taxi", "takeoff", "initial_climb", "approach", "landing"};
  return keys[p];
}

const char* PhaseName(Phase p) {
  static const char* const names[kPhaseCount] = {"clean", "taxi", "take-off", "initial climb", "approach", "landing"};
  return names[p];
}

double PhaseCd0(const PhaseRow& row, Phase p) {
  switch (p) {
    case kClean: return row.cd0_clean;
    case kTaxi: return row.cd0_taxi;
    case kTakeoff: return row.cd0_to;
    case kInitialClimb: return row.cd0_ic;
    case kApproach: return row.cd0_ap;
    case kLanding: return row.cd0_ld;
    default: return NAN;
  }
}

const PolarReferences& PolarReferences::Builtin() {
  static const PolarReferences refs = FromText(std::string(internal::EmbeddedFile("paper_table_viii.csv")),
                                               aircraft::AircraftDatabase::Builtin());
  return refs;
}

PolarReferences PolarReferences::FromText(const std::string& paper_csv, const aircraft::AircraftDatabase& db,
                                          const std::string& paper_name) {
  PolarReferences refs;
  const internal::CsvTable t = internal::ParseCsvTable(paper_csv, paper_name);
  for (const char* col : {"typecode", "k", "e"}) t.Column(col);  // a missing column fails before any row
  for (const char* col : kPaperColumns) t.Column(col);
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const std::string key = internal::Upper(internal::Trim(t.Cell(i, "typecode")));
    if (key.empty()) throw io::DataError(paper_name, t.lines[i], t.Column("typecode") + 1, "empty typecode");
    if (refs.by_type_.count(key))
      throw io::DataError(paper_name, t.lines[i], t.Column("typecode") + 1, "type " + key + " appears twice");
    PolarReference& r = refs.by_type_[key];
    r.typecode = key;
    for (int p = 0; p < kPhaseCount; ++p) r.paper_cd0[p] = t.Number(i, kPaperColumns[p], NAN);
    r.paper_k = t.Number(i, "k", NAN);
    r.paper_e = t.Number(i, "e", NAN);
  }
  for (const std::string& type : db.Typecodes()) {
    const aircraft::AircraftSpec ac = db.Find(type);
    const std::string key = internal::Upper(ac.typecode);
    PolarReference& r = refs.by_type_[key];
    r.typecode = key;
    r.openap_cd0 = PositiveOrNan(ac.openap_cd0);
    r.openap_k = PositiveOrNan(ac.openap_k);
    r.openap_e = PositiveOrNan(ac.openap_e);
  }
  return refs;
}

PolarReference PolarReferences::Find(const std::string& typecode) const {
  const std::string key = internal::Upper(internal::Trim(typecode));
  const auto it = by_type_.find(key);
  if (it != by_type_.end()) return it->second;
  PolarReference none;
  none.typecode = key;
  return none;
}

Difference MakeDifference(double fitted, double fitted_sd, double reference) {
  Difference d;
  d.fitted = fitted;
  d.fitted_sd = fitted_sd;
  d.reference = reference;
  if (std::isfinite(reference) && std::isfinite(fitted)) {
    d.diff = fitted - reference;
    if (std::isfinite(fitted_sd) && fitted_sd > 0) d.diff_sd = d.diff / fitted_sd;
  }
  return d;
}

PolarComparison ComparePolar(const PhaseRow& row, const PolarReference& ref) {
  PolarComparison c;
  c.typecode = row.typecode;
  c.source = row.source;
  c.n_flights = row.n_flights;
  for (int p = 0; p < kPhaseCount; ++p)
    c.paper_cd0[p] = MakeDifference(PhaseCd0(row, static_cast<Phase>(p)), row.cd0_sd, ref.paper_cd0[p]);
  c.paper_k = MakeDifference(row.k, row.k_sd, ref.paper_k);
  c.paper_e = MakeDifference(row.e, row.e_sd, ref.paper_e);
  c.openap_cd0 = MakeDifference(row.cd0_clean, row.cd0_sd, ref.openap_cd0);
  c.openap_k = MakeDifference(row.k, row.k_sd, ref.openap_k);
  c.openap_e = MakeDifference(row.e, row.e_sd, ref.openap_e);
  return c;
}

std::vector<PolarComparison> ComparePolars(const std::vector<PhaseRow>& rows, const PolarReferences& refs) {
  std::vector<PolarComparison> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(ComparePolar(r, refs.Find(r.typecode)));
  return out;
}

std::string PolarComparisonMarkdown(const std::vector<PolarComparison>& rows) {
  std::string s =
      "# Drag polar against published values\n\n"
      "Fitted values (posterior mean ± sd, or MAP ± Laplace sd: column `source`) next to Table VIII of "
      "Sun, Hoekstra & Ellerbroek (2018) and OpenAP's clean drag polar. A reference cell reads "
      "`value (fitted - value; that difference in fitted sd)`; — means the source has no value for the type. "
      "Phase C_D0 is the fitted clean C_D0 plus constant flap and landing-gear increments, so every phase "
      "carries the clean sd and differs from the paper by about the clean difference, up to the paper's rounding "
      "(3 decimals) and its gear values. Flagged: a difference beyond " +
      Format("%.0f", kFlagSd) + " sd, or fewer than " + std::to_string(kFewFlights) +
      " flights (few flights). e is often prior-dominated in a climb window (`identifiability` in summary.json): "
      "read its differences with the prior in mind.\n\n";
  if (rows.empty()) return s + "No type was fitted.\n";

  s += "## Clean configuration\n\n"
       "| type | flights | source | C_D0 | paper C_D0 | OpenAP C_D0 | k | paper k | OpenAP k | e | paper e | "
       "OpenAP e | flag |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : rows) {
    std::string flags;
    AddFlag(&flags, "C_D0 vs paper", c.paper_cd0[kClean]);
    AddFlag(&flags, "C_D0 vs OpenAP", c.openap_cd0);
    AddFlag(&flags, "k vs paper", c.paper_k);
    AddFlag(&flags, "k vs OpenAP", c.openap_k);
    AddFlag(&flags, "e vs paper", c.paper_e);
    AddFlag(&flags, "e vs OpenAP", c.openap_e);
    s += "| " + c.typecode + " | " + std::to_string(c.n_flights) + " | " + ToString(c.source) + " | " +
         FittedCell(c.paper_cd0[kClean], "%.4f") + " | " + ReferenceCell(c.paper_cd0[kClean], "%.4f", "%+.4f") +
         " | " + ReferenceCell(c.openap_cd0, "%.4f", "%+.4f") + " | " + FittedCell(c.paper_k, "%.4f") + " | " +
         ReferenceCell(c.paper_k, "%.4f", "%+.4f") + " | " + ReferenceCell(c.openap_k, "%.4f", "%+.4f") + " | " +
         FittedCell(c.paper_e, "%.3f") + " | " + ReferenceCell(c.paper_e, "%.3f", "%+.3f") + " | " +
         ReferenceCell(c.openap_e, "%.3f", "%+.3f") + " | " + FinishFlags(flags, c) + " |\n";
  }

  s += "\n## Flight phases (C_D0 against the paper)\n\n| type | flights | C_D0 sd |";
  std::string rule = "|---|---|---|";
  for (int p = kTaxi; p < kPhaseCount; ++p) {
    s += std::string(" ") + PhaseName(static_cast<Phase>(p)) + " | paper " + PhaseName(static_cast<Phase>(p)) + " |";
    rule += "---|---|";
  }
  s += " flag |\n" + rule + "---|\n";
  for (const auto& c : rows) {
    const double sd = c.paper_cd0[kClean].fitted_sd;
    s += "| " + c.typecode + " | " + std::to_string(c.n_flights) + " | " +
         (std::isfinite(sd) ? Format("%.4f", sd) : std::string(kDash)) + " |";
    std::string flags;
    for (int p = kTaxi; p < kPhaseCount; ++p) {
      const Difference& d = c.paper_cd0[p];
      s += " " + (std::isfinite(d.fitted) ? Format("%.4f", d.fitted) : std::string(kDash)) + " | " +
           ReferenceCell(d, "%.4f", "%+.4f") + " |";
      AddFlag(&flags, PhaseName(static_cast<Phase>(p)), d);
    }
    s += " " + FinishFlags(flags, c) + " |\n";
  }
  return s;
}

std::string PolarComparisonCsv(const std::vector<PolarComparison>& rows) {
  std::string s =
      "typecode,n_flights,source,quantity,reference,fitted,fitted_sd,reference_value,diff,diff_sd,beyond_2sd,"
      "few_flights\n";
  for (const auto& c : rows) {
    auto line = [&](const std::string& quantity, const char* reference, const Difference& d) {
      s += CsvField(c.typecode) + "," + std::to_string(c.n_flights) + "," + CsvField(ToString(c.source)) + "," + quantity +
           "," + reference + "," + CsvNumber(d.fitted, "%.5f") + "," + CsvNumber(d.fitted_sd, "%.5f") + "," +
           CsvNumber(d.reference, "%.5f") + "," + CsvNumber(d.diff, "%.5f") + "," + CsvNumber(d.diff_sd, "%.3f") +
           "," + (d.beyond_flag_sd() ? "1" : "0") + "," + (c.few_flights() ? "1" : "0") + "\n";
    };
    for (int p = 0; p < kPhaseCount; ++p)
      line(std::string("cd0_") + PhaseKey(static_cast<Phase>(p)), "paper", c.paper_cd0[p]);
    line("k", "paper", c.paper_k);
    line("e", "paper", c.paper_e);
    line("cd0_clean", "openap", c.openap_cd0);
    line("k", "openap", c.openap_k);
    line("e", "openap", c.openap_e);
  }
  return s;
}

}  // namespace ste::fit
