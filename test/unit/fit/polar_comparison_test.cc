// The comparison report against the paper's Table VIII and OpenAP's clean polar:
// the embedded references equal the facts, differences match hand arithmetic,
// missing references render "—", and the flags follow |diff| > 2 sd and
// n_flights < 3.
#include "ste/fit/polar_comparison.h"

#include <gtest/gtest.h>

#include <sstream>

#include "internal/csv_table.h"
#include "ste/io/errors.h"
#include "test_util.h"

namespace ste::fit {
namespace {

// A320 row of the paper's Table VIII as transcribed in the project facts
// (shared data/facts/paper_table_viii_dragpolar.csv) and OpenAP 2.6.2's clean
// polar (data/aircraft.csv: openap_cd0, openap_k, openap_e).
constexpr double kPaperCd0[kPhaseCount] = {0.023, 0.055, 0.078, 0.043, 0.053, 0.12};
constexpr double kPaperK = 0.0334, kPaperE = 0.922;
constexpr double kOpenapCd0 = 0.018, kOpenapK = 0.039, kOpenapE = 0.799;

// Hand-set fitted values (not MakePhaseRow, so that every difference is plain arithmetic).
PhaseRow FittedA320(int n_flights = 4) {
  PhaseRow r;
  r.typecode = "A320";
  r.n_flights = n_flights;
  r.source = EstimateSource::kPosterior;
  r.cd0_clean = 0.0190;
  r.cd0_taxi = 0.0500;
  r.cd0_to = 0.0740;
  r.cd0_ic = 0.0390;
  r.cd0_ap = 0.0490;
  r.cd0_ld = 0.1150;
  r.cd0_sd = 0.0010;
  r.k = 0.0360;
  r.k_sd = 0.0010;
  r.e = 0.850;
  r.e_sd = 0.030;
  return r;
}

// Cells of the row of `type` in the markdown table under heading number `table` (0 or 1).
std::vector<std::string> MarkdownRow(const std::string& md, int table, const std::string& type) {
  size_t pos = 0;
  for (int i = 0; i <= table; ++i) {
    pos = md.find("\n## ", pos);
    if (pos == std::string::npos) return {};
    ++pos;
  }
  const size_t end = md.find("\n## ", pos);
  std::istringstream in(md.substr(pos, end == std::string::npos ? std::string::npos : end - pos));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| " + type + " |", 0) != 0) continue;
    std::vector<std::string> cells;
    size_t b = 2;
    for (size_t e; (e = line.find(" |", b)) != std::string::npos; b = e + 3) cells.push_back(line.substr(b, e - b));
    return cells;
  }
  return {};
}

TEST(PolarComparison, BuiltinReferencesEqualTheFacts) {
  const auto facts = internal::ReadCsvTable(test::SourcePath("data/reference/paper_table_viii.csv"));
  const auto& refs = PolarReferences::Builtin();
  const char* cols[kPhaseCount] = {"cd0_clean",         "cd0_taxi",     "cd0_takeoff",
                                   "cd0_initial_climb", "cd0_approach", "cd0_landing"};
  ASSERT_EQ(facts.rows.size(), 20u);
  for (size_t i = 0; i < facts.rows.size(); ++i) {
    const PolarReference r = refs.Find(facts.Cell(i, "typecode"));
    SCOPED_TRACE(r.typecode);
    for (int p = 0; p < kPhaseCount; ++p) EXPECT_EQ(r.paper_cd0[p], facts.Number(i, cols[p], NAN));
    EXPECT_EQ(r.paper_k, facts.Number(i, "k", NAN));
    EXPECT_EQ(r.paper_e, facts.Number(i, "e", NAN));
  }
  const PolarReference a320 = refs.Find("a320");  // case-insensitive
  EXPECT_EQ(a320.openap_cd0, kOpenapCd0);
  EXPECT_EQ(a320.openap_k, kOpenapK);
  EXPECT_EQ(a320.openap_e, kOpenapE);
  EXPECT_EQ(a320.paper_cd0[kClean], kPaperCd0[kClean]);
}

TEST(PolarComparison, DifferencesMatchHandArithmeticForTheA320) {
  const PolarComparison c = ComparePolar(FittedA320(), PolarReferences::Builtin().Find("A320"));
  // fitted - paper per phase: 0.0190-0.023, 0.0500-0.055, 0.0740-0.078, 0.0390-0.043, 0.0490-0.053, 0.1150-0.12.
  const double diff[kPhaseCount] = {-0.004, -0.005, -0.004, -0.004, -0.004, -0.005};
  for (int p = 0; p < kPhaseCount; ++p) {
    SCOPED_TRACE(PhaseName(static_cast<Phase>(p)));
    EXPECT_EQ(c.paper_cd0[p].reference, kPaperCd0[p]);
    EXPECT_NEAR(c.paper_cd0[p].diff, diff[p], 1e-12);
    EXPECT_NEAR(c.paper_cd0[p].diff_sd, diff[p] / 0.001, 1e-9);
    EXPECT_EQ(c.paper_cd0[p].fitted_sd, 0.001);  // the clean sd for every phase
  }
  EXPECT_NEAR(c.paper_k.diff, 0.0360 - kPaperK, 1e-12);  // +0.0026
  EXPECT_NEAR(c.paper_k.diff_sd, 2.6, 1e-9);
  EXPECT_NEAR(c.paper_e.diff, 0.850 - kPaperE, 1e-12);  // -0.072
  EXPECT_NEAR(c.paper_e.diff_sd, -2.4, 1e-9);
  EXPECT_NEAR(c.openap_cd0.diff, 0.001, 1e-12);
  EXPECT_NEAR(c.openap_cd0.diff_sd, 1.0, 1e-9);
  EXPECT_NEAR(c.openap_k.diff, -0.003, 1e-12);
  EXPECT_NEAR(c.openap_k.diff_sd, -3.0, 1e-9);
  EXPECT_NEAR(c.openap_e.diff, 0.051, 1e-12);
  EXPECT_NEAR(c.openap_e.diff_sd, 1.7, 1e-9);

  const std::string md = PolarComparisonMarkdown({c});
  const auto clean = MarkdownRow(md, 0, "A320");
  ASSERT_EQ(clean.size(), 13u) << md;
  EXPECT_EQ(clean[1], "4");
  EXPECT_EQ(clean[2], "posterior");
  EXPECT_EQ(clean[3], "0.0190 ± 0.0010");
  EXPECT_EQ(clean[4], "0.0230 (-0.0040; -4.0 sd)");
  EXPECT_EQ(clean[5], "0.0180 (+0.0010; +1.0 sd)");
  EXPECT_EQ(clean[7], "0.0334 (+0.0026; +2.6 sd)");
  EXPECT_EQ(clean[8], "0.0390 (-0.0030; -3.0 sd)");
  EXPECT_EQ(clean[10], "0.922 (-0.072; -2.4 sd)");
  EXPECT_EQ(clean[11], "0.799 (+0.051; +1.7 sd)");
  EXPECT_EQ(clean[12], "C_D0 vs paper -4.0 sd; k vs paper +2.6 sd; k vs OpenAP -3.0 sd; e vs paper -2.4 sd");
  const auto phases = MarkdownRow(md, 1, "A320");
  ASSERT_EQ(phases.size(), 14u) << md;
  EXPECT_EQ(phases[2], "0.0010");
  EXPECT_EQ(phases[3], "0.0500");
  EXPECT_EQ(phases[4], "0.0550 (-0.0050; -5.0 sd)");
  EXPECT_EQ(phases[12], "0.1200 (-0.0050; -5.0 sd)");
}

TEST(PolarComparison, MissingReferencesRenderDash) {
  PhaseRow neo = FittedA320();
  neo.typecode = "A20N";  // OpenAP has a polar, the paper has no row
  PhaseRow unknown = FittedA320();
  unknown.typecode = "ZZZZ";  // in neither
  const auto c = ComparePolars({neo, unknown}, PolarReferences::Builtin());
  EXPECT_FALSE(c[0].paper_k.has_reference());
  EXPECT_TRUE(std::isnan(c[0].paper_k.diff));
  EXPECT_TRUE(c[0].openap_k.has_reference());
  const std::string md = PolarComparisonMarkdown(c);

  const auto a20n = MarkdownRow(md, 0, "A20N");
  ASSERT_EQ(a20n.size(), 13u) << md;
  EXPECT_EQ(a20n[4], "—");
  EXPECT_EQ(a20n[5], "0.0170 (+0.0020; +2.0 sd)");
  EXPECT_EQ(a20n[7], "—");
  EXPECT_EQ(a20n[10], "—");
  const auto zzzz = MarkdownRow(md, 0, "ZZZZ");
  ASSERT_EQ(zzzz.size(), 13u);
  for (int i : {4, 5, 7, 8, 10, 11}) EXPECT_EQ(zzzz[i], "—") << i;
  EXPECT_EQ(zzzz[12], "");  // nothing to compare, enough flights: no flag
  const auto zzzz_phases = MarkdownRow(md, 1, "ZZZZ");
  ASSERT_EQ(zzzz_phases.size(), 14u);
  for (int i = 4; i <= 12; i += 2) EXPECT_EQ(zzzz_phases[i], "—") << i;

  // In the CSV a missing reference leaves its cells empty.
  const std::string csv = PolarComparisonCsv(c);
  EXPECT_NE(csv.find("\nZZZZ,4,posterior,k,openap,0.03600,0.00100,,,,0,0\n"), std::string::npos) << csv;
}

TEST(PolarComparison, FlagsBeyondTwoSdAndFewFlights) {
  // 1.9 sd is not flagged, 2.1 sd is (|diff| > 2 sd, strictly).
  EXPECT_FALSE(MakeDifference(0.0019, 0.001, 0.0).beyond_flag_sd());
  EXPECT_TRUE(MakeDifference(0.0021, 0.001, 0.0).beyond_flag_sd());
  EXPECT_TRUE(MakeDifference(-0.0021, 0.001, 0.0).beyond_flag_sd());
  // Without a positive sd there is no sd multiple, hence no flag.
  const Difference no_sd = MakeDifference(0.05, 0.0, 0.02);
  EXPECT_NEAR(no_sd.diff, 0.03, 1e-15);
  EXPECT_TRUE(std::isnan(no_sd.diff_sd));
  EXPECT_FALSE(no_sd.beyond_flag_sd());

  // Close to every reference: only the flight count can flag.
  PhaseRow r = FittedA320(2);
  r.cd0_clean = 0.0205;  // -1.25 sd vs paper (0.023), +1.25 sd vs OpenAP (0.018)
  r.cd0_sd = 0.002;
  r.cd0_taxi = 0.054, r.cd0_to = 0.077, r.cd0_ic = 0.042, r.cd0_ap = 0.052, r.cd0_ld = 0.119;
  r.k = 0.0360, r.k_sd = 0.002;  // +1.3 sd vs paper, -1.5 sd vs OpenAP
  r.e = 0.86, r.e_sd = 0.04;     // -1.55 sd vs paper, +1.53 sd vs OpenAP
  const auto& refs = PolarReferences::Builtin();
  std::string md = PolarComparisonMarkdown({ComparePolar(r, refs.Find("A320"))});
  EXPECT_EQ(MarkdownRow(md, 0, "A320").at(12), "few flights");
  EXPECT_EQ(MarkdownRow(md, 1, "A320").at(13), "few flights");
  r.n_flights = 3;
  md = PolarComparisonMarkdown({ComparePolar(r, refs.Find("A320"))});
  EXPECT_EQ(MarkdownRow(md, 0, "A320").at(12), "");
  EXPECT_EQ(MarkdownRow(md, 1, "A320").at(13), "");

  // One phase beyond 2 sd: the phase table names it, the clean table does not.
  r.cd0_ld = 0.125;  // paper 0.12: +2.5 sd
  md = PolarComparisonMarkdown({ComparePolar(r, refs.Find("A320"))});
  EXPECT_EQ(MarkdownRow(md, 0, "A320").at(12), "");
  EXPECT_EQ(MarkdownRow(md, 1, "A320").at(13), "landing +2.5 sd");
  r.n_flights = 1;
  md = PolarComparisonMarkdown({ComparePolar(r, refs.Find("A320"))});
  EXPECT_EQ(MarkdownRow(md, 1, "A320").at(13), "landing +2.5 sd; few flights");
  const std::string csv = PolarComparisonCsv({ComparePolar(r, refs.Find("A320"))});
  EXPECT_NE(csv.find("\nA320,1,posterior,cd0_landing,paper,0.12500,0.00200,0.12000,0.00500,2.500,1,1\n"),
            std::string::npos)
      << csv;
}

TEST(PolarComparison, CsvHasTheDocumentedColumns) {
  const std::string csv = PolarComparisonCsv(ComparePolars({FittedA320()}, PolarReferences::Builtin()));
  std::istringstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header,
            "typecode,n_flights,source,quantity,reference,fitted,fitted_sd,reference_value,diff,diff_sd,beyond_2sd,"
            "few_flights");
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 11u);  // 6 phases + k + e against the paper, C_D0, k, e against OpenAP
  EXPECT_EQ(lines[0], "A320,4,posterior,cd0_clean,paper,0.01900,0.00100,0.02300,-0.00400,-4.000,1,0");
  EXPECT_EQ(lines[6], "A320,4,posterior,k,paper,0.03600,0.00100,0.03340,0.00260,2.600,1,0");
  EXPECT_EQ(lines[8], "A320,4,posterior,cd0_clean,openap,0.01900,0.00100,0.01800,0.00100,1.000,0,0");
  EXPECT_EQ(lines[10], "A320,4,posterior,e,openap,0.85000,0.03000,0.79900,0.05100,1.700,0,0");
  EXPECT_EQ(PolarComparisonCsv({}), header + "\n");
}

TEST(PolarComparison, ReferenceTableErrorsNameFileLineAndColumn) {
  const auto& db = aircraft::AircraftDatabase::Builtin();
  try {
    PolarReferences::FromText("typecode,cd0_clean,k,e\nA320,0.023,0.0334,0.922\n", db, "t8.csv");
    FAIL() << "a missing phase column must throw";
  } catch (const io::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("t8.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing column 'cd0_taxi'"), std::string::npos) << e.what();
  }
  const std::string head = "typecode,cd0_clean,cd0_taxi,cd0_takeoff,cd0_initial_climb,cd0_approach,cd0_landing,k,e\n";
  try {
    PolarReferences::FromText(head + "A320,0.023,,,,,,0.0334,0.922\na320,0.02,,,,,,0.03,0.9\n", db, "t8.csv");
    FAIL() << "a repeated type must throw";
  } catch (const io::DataError& e) {
    EXPECT_EQ(std::string(e.what()), "t8.csv:3:1: type A320 appears twice");
  }
  try {
    PolarReferences::FromText(head + "A320,x,,,,,,0.0334,0.922\n", db, "t8.csv");
    FAIL() << "a non-numeric cell must throw";
  } catch (const io::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("t8.csv:2:2:"), std::string::npos) << e.what();
  }
  // Empty cells are missing values, not zeros.
  const auto refs = PolarReferences::FromText(head + "A320,0.023,,,,,,0.0334,0.922\n", db, "t8.csv");
  EXPECT_TRUE(std::isnan(refs.Find("A320").paper_cd0[kTaxi]));
  EXPECT_EQ(refs.Find("A320").paper_cd0[kClean], 0.023);
}

}  // namespace
}  // namespace ste::fit
