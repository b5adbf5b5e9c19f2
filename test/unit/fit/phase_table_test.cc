// The all-phase table's arithmetic against the paper's Tables VII and VIII:
// eq. 7 with OpenAP 2.6.2 MTOW and wing area reproduces Table VII, and clean
// C_D0 + increments reproduces Table VIII's phase columns (both printed to
// 3 decimals, so rounding allows 0.0005 per printed value).
#include "ste/fit/phase_table.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "internal/csv_table.h"
#include "test_util.h"

namespace ste::fit {
namespace {

TEST(PhaseTable, GearIncrementReproducesTableVII) {
  const auto t = internal::ReadCsvTable(test::SourcePath("data/reference/paper_table_vii.csv"));
  const auto& db = aircraft::AircraftDatabase::Builtin();
  int checked = 0;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    // The facts flag A321, A333 (paper 4-6 % off the recomputed value) and B734
    // (the paper used another wing area) as not reproducible from OpenAP data.
    if (t.Cell(i, "recalc_matches_within_0.0006") != "yes") continue;
    const auto ac = db.Find(t.Cell(i, "typecode"));
    SCOPED_TRACE(ac.typecode);
    EXPECT_NEAR(GearDragIncrement(ac, 5.8e-5), t.Number(i, "dcd0_gear_taxi", NAN), 0.0006);
    EXPECT_NEAR(GearDragIncrement(ac, 4.5e-5), t.Number(i, "dcd0_gear_takeoff", NAN), 0.0006);
    EXPECT_NEAR(GearDragIncrement(ac, 3.16e-5), t.Number(i, "dcd0_gear_landing", NAN), 0.0006);
    ++checked;
  }
  EXPECT_GE(checked, 17);
}

TEST(PhaseTable, PhaseColumnsReproduceTableVIII) {
  const auto t = internal::ReadCsvTable(test::SourcePath("data/reference/paper_table_viii.csv"));
  const auto& db = aircraft::AircraftDatabase::Builtin();
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const std::string type = t.Cell(i, "typecode");
    if (type == "B734") continue;  // its Table VII gear values use another wing area (see data/README.md)
    SCOPED_TRACE(type);
    const auto ac = db.Find(type);
    const PhaseRow r = MakePhaseRow(ac, t.Number(i, "cd0_clean", NAN), 0.001, t.Number(i, "k", NAN), 0.0,
                                    t.Number(i, "e", NAN), 0.0, 1, {});
    // Up to 0.0006 gear recomputation difference plus two 3-decimal roundings.
    const double tol = 0.0016;
    EXPECT_NEAR(r.cd0_taxi, t.Number(i, "cd0_taxi", NAN), tol);
    EXPECT_NEAR(r.cd0_to, t.Number(i, "cd0_takeoff", NAN), tol);
    EXPECT_NEAR(r.cd0_ic, t.Number(i, "cd0_initial_climb", NAN), 1e-9);  // flaps only: exact
    EXPECT_NEAR(r.cd0_ap, t.Number(i, "cd0_approach", NAN), 1e-9);
    EXPECT_NEAR(r.cd0_ld, t.Number(i, "cd0_landing", NAN), tol);
    EXPECT_DOUBLE_EQ(r.cd0_sd, 0.001);
  }
}

TEST(PhaseTable, CsvHasTheDocumentedColumns) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const std::string csv = PhaseTableCsv({MakePhaseRow(ac, 0.023, 0.002, 0.0334, 0.001, 0.922, 0.03, 4, {})});
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "typecode,n_flights,source,cd0_clean,cd0_taxi,cd0_to,cd0_ic,cd0_ap,cd0_ld,k,e,cd0_sd,k_sd,e_sd,"
            "dcd0_gear_taxi,dcd0_gear_to,dcd0_gear_ld,warning");
  EXPECT_NE(csv.find("A320,4,map,0.02300,"), std::string::npos);
  EXPECT_EQ(csv.back(), '\n');
  EXPECT_EQ(csv[csv.size() - 2], ',');  // no warning: an empty last cell
}

TEST(PhaseTable, WarningColumnAndVersionedJson) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  PhaseRow row = MakePhaseRow(ac, 0.0005, 0.002, 0.0334, 0.001, 0.99, 0.03, 1, {});
  row.warning = "C_D0 piled at 0; few flights";
  const std::string csv = PhaseTableCsv({row});
  EXPECT_NE(csv.find(",C_D0 piled at 0; few flights\n"), std::string::npos) << csv;
  row.warning = "a, b";
  EXPECT_NE(PhaseTableCsv({row}).find(",\"a, b\"\n"), std::string::npos);  // quoted: it holds the delimiter
  const auto j = nlohmann::ordered_json::parse(PhaseTableJson({row}));  // keeps the file's key order
  EXPECT_EQ(j.begin().key(), "schema_version");
  EXPECT_EQ(j["schema_version"], 1);
  ASSERT_EQ(j["rows"].size(), 1u);
  EXPECT_EQ(j["rows"][0]["warning"], "a, b");
  EXPECT_EQ(j["rows"][0]["typecode"], "A320");
}

}  // namespace
}  // namespace ste::fit
