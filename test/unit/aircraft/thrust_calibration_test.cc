// The thrust calibration table: the shipped rows, the look-up with its default
// row, and bad tables rejected with file, line and column.
#include "ste/aircraft/thrust_calibration.h"

#include <gtest/gtest.h>

#include <functional>

#include "ste/aircraft/aircraft_db.h"
#include "ste/io/errors.h"

namespace ste::aircraft {
namespace {

TEST(ThrustCalibration, BuiltinHasTheRecorderEngineAndADefault) {
  const ThrustCalibrationTable& t = ThrustCalibrationTable::Builtin();
  const ThrustCalibration* a320 = t.Find(AircraftDatabase::Builtin().Find("A320").engine.name);
  ASSERT_NE(a320, nullptr);
  EXPECT_FALSE(a320->is_default());
  EXPECT_EQ(a320->flights, 1);
  // The fuel-flow figure lies above the model (f > 1) and its sd is stated.
  EXPECT_GT(a320->factor, 1.0);
  EXPECT_GT(a320->log_sd, 0.0);
  const ThrustCalibration* other = t.Find("GE90-115B");
  ASSERT_NE(other, nullptr);
  EXPECT_TRUE(other->is_default());
  EXPECT_EQ(other->flights, 0);
  EXPECT_GT(other->log_sd, a320->log_sd);  // a transferred prior is wider
  EXPECT_EQ(t.Find("cfm56-5b4"), a320);    // names compare case-insensitively
}

TEST(ThrustCalibration, TableWithoutDefaultFindsNothingElse) {
  const auto t = ThrustCalibrationTable::FromText("engine,factor,log_sd\nX1,1.1,0.02\n", "cal.csv");
  EXPECT_NE(t.Find("X1"), nullptr);
  EXPECT_EQ(t.Find("X2"), nullptr);
  EXPECT_EQ(t.Find("X1")->Level().mean, 1.1);
  EXPECT_EQ(t.Find("X1")->Level().log_sd, 0.02);
}

void ExpectBad(const std::string& text, int line, int column, const std::string& words) {
  try {
    ThrustCalibrationTable::FromText(text, "cal.csv");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const io::DataError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cal.csv"), std::string::npos) << e.what();
  }
}

TEST(ThrustCalibration, BadTablesNameLineAndColumn) {
  ExpectBad("engine,factor,log_sd\nX1,3.0,0.02\n", 2, 2, "factor");
  ExpectBad("engine,factor,log_sd\nX1,abc,0.02\n", 2, 2, "");
  ExpectBad("engine,factor,log_sd\nX1,1.1,-1\n", 2, 3, "log_sd");
  ExpectBad("engine,factor,log_sd\nX1,1.1,0.1\nx1,1.2,0.1\n", 3, 1, "repeats line 2");
  ExpectBad("engine,factor,log_sd\n,1.1,0.1\n", 2, 1, "empty engine");
  ExpectBad("engine,factor,log_sd,flights\nX1,1.1,0.1,2.5\n", 2, 4, "flights");
  EXPECT_THROW(ThrustCalibrationTable::FromText("engine,factor\nX1,1.1\n", "cal.csv"), io::DataError);
}

TEST(ThrustCalibration, CsvRoundTrip) {
  ThrustCalibration r;
  r.engine = "CFM56-5B4";
  r.factor = 1.2345;
  r.log_sd = 0.05;
  r.flights = 2;
  r.types = "A320";
  r.method = "with, a comma and \"quotes\"";
  const auto t = ThrustCalibrationTable::FromText(ThrustCalibrationCsv({r}), "round.csv");
  ASSERT_EQ(t.records().size(), 1u);
  EXPECT_EQ(t.records()[0].engine, r.engine);
  EXPECT_NEAR(t.records()[0].factor, r.factor, 1e-4);
  EXPECT_EQ(t.records()[0].flights, 2);
  EXPECT_EQ(t.records()[0].method, r.method);
}

}  // namespace
}  // namespace ste::aircraft
