// A user's aircraft and engine rows laid over the built-in tables.
#include "ste/aircraft/aircraft_db.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "ste/io/errors.h"

namespace ste::aircraft {
namespace {

const char* kAircraftHeader =
    "typecode,name,wing_area_m2,wing_span_m,aspect_ratio,mtow_kg,oew_kg,mlw_kg,max_fuel_kg,n_engines,"
    "engine_default,engine_max_thrust,cruise_height_m,cruise_mach,mmo,vmo_kt,flap_type,in_paper_2018,"
    "openap_cd0,openap_k,openap_e\n";
const char* kEnginesHeader =
    "name,manufacturer,bpr,max_thrust_N,cruise_thrust_N,cruise_mach,cruise_alt_ft,ff_to_kg_s,ff_co_kg_s,"
    "ff_app_kg_s,ff_idl_kg_s\n";

// The line, column and message of the DataError `f` throws.
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const io::DataError& e) {
    return std::to_string(e.line()) + ":" + std::to_string(e.column()) + " " + e.what();
  }
  return "no error";
}

TEST(AircraftDatabaseOverlay, AddsANewTypeWithANewEngine) {
  const std::string aircraft = std::string(kAircraftHeader) +
                               "XT20,Test jet,100,30,9,60000,35000,,,2,TESTFAN-1,,11000,0.78,,,,no,,,\n";
  const std::string engines = std::string(kEnginesHeader) + "TESTFAN-1,Test,5.5,110000,,,,,0.9,,\n";
  const AircraftDatabase& builtin = AircraftDatabase::Builtin();
  ASSERT_FALSE(builtin.Has("XT20"));
  const AircraftDatabase db = builtin.WithText(aircraft, engines, "user_aircraft.csv", "user_engines.csv");
  ASSERT_TRUE(db.Has("xt20"));
  const AircraftSpec s = db.Find("XT20");
  EXPECT_EQ(s.name, "Test jet");
  EXPECT_EQ(s.wing_area_m2, 100);
  EXPECT_EQ(s.n_engines, 2);
  EXPECT_EQ(s.engine.name, "TESTFAN-1");
  EXPECT_EQ(s.engine.max_thrust_N, 110000);
  EXPECT_EQ(s.engine_max_thrust, "TESTFAN-1");  // empty: the default engine
  EXPECT_EQ(db.Find("XT20", EngineChoice::kMaxThrust).engine.name, "TESTFAN-1");
  // The built-in types stay, and the built-in table is unchanged.
  EXPECT_EQ(db.Typecodes().size(), builtin.Typecodes().size() + 1);
  EXPECT_EQ(db.Find("B738").wing_area_m2, builtin.Find("B738").wing_area_m2);
  EXPECT_FALSE(AircraftDatabase::Builtin().Has("XT20"));
}

TEST(AircraftDatabaseOverlay, OverridesATypeAndAnEngineByName) {
  const AircraftSpec b738 = AircraftDatabase::Builtin().Find("B738");
  const std::string aircraft = std::string(kAircraftHeader) + "b738,Boeing 737-800 (user),130,35.8,9.86,79000,41400,,,2," +
                               b738.engine_default + "," + b738.engine_max_thrust + ",11000,0.78,,,,no,,,\n";
  const physics::EngineSpec& cfm = AircraftDatabase::Builtin().Engine(b738.engine_default);
  const std::string engines = std::string(kEnginesHeader) + cfm.name + ",Test,5.1," +
                              std::to_string(cfm.max_thrust_N + 1000) + ",,,,,0.9,,\n";
  const AircraftDatabase db = AircraftDatabase::Builtin().WithText(aircraft, engines);
  const AircraftSpec s = db.Find("B738");
  EXPECT_EQ(s.name, "Boeing 737-800 (user)");
  EXPECT_EQ(s.wing_area_m2, 130);
  EXPECT_NE(s.wing_area_m2, b738.wing_area_m2);
  EXPECT_EQ(s.engine.max_thrust_N, cfm.max_thrust_N + 1000);
  EXPECT_EQ(db.Typecodes().size(), AircraftDatabase::Builtin().Typecodes().size());
  // Other types that use the engine see the user's values too.
  for (const auto& t : db.Typecodes()) {
    if (db.Find(t).engine_default == cfm.name) {
      EXPECT_EQ(db.Find(t).engine.max_thrust_N, cfm.max_thrust_N + 1000) << t;
    }
  }
}

TEST(AircraftDatabaseOverlay, OnlyTheRequiredColumnsAreNeeded) {
  const AircraftSpec a320 = AircraftDatabase::Builtin().Find("A320");
  const std::string aircraft = "typecode,wing_area_m2,aspect_ratio,mtow_kg,oew_kg,n_engines,engine_default\n"
                               "XT21,122.6,9.5,78000,42600,2," + a320.engine_default + "\n";
  const AircraftDatabase db = AircraftDatabase::Builtin().WithText(aircraft, "");
  const AircraftSpec s = db.Find("XT21");
  EXPECT_EQ(s.engine.name, a320.engine_default);
  EXPECT_EQ(s.cruise_height_m, 11000.0);  // the built-in table's fallback
}

TEST(AircraftDatabaseOverlay, BadRowsNameFileLineAndColumn) {
  const AircraftDatabase& db = AircraftDatabase::Builtin();
  const std::string engine = db.Find("A320").engine_default;
  auto with = [&](const std::string& row) {
    return ErrorOf([&] { db.WithText(std::string(kAircraftHeader) + row, "", "user.csv", "engines.csv"); });
  };
  // wing_area_m2 is column 3, n_engines 10, engine_default 11, mtow_kg 6.
  std::string e = with("XT22,x,abc,30,9,60000,35000,,,2," + engine + ",,,,,,,,,,\n");
  EXPECT_EQ(e.substr(0, 4), "2:3 ") << e;
  EXPECT_NE(e.find("user.csv:2:3:"), std::string::npos) << e;
  e = with("XT22,x,100,30,9,60000,35000,,,2.5," + engine + ",,,,,,,,,,\n");
  EXPECT_EQ(e.substr(0, 5), "2:10 ") << e;
  e = with("XT22,x,100,30,9,60000,35000,,,2,NO-SUCH-ENGINE,,,,,,,,,,\n");
  EXPECT_EQ(e.substr(0, 5), "2:11 ") << e;
  EXPECT_NE(e.find("NO-SUCH-ENGINE"), std::string::npos) << e;
  e = with("XT22,x,100,30,9,30000,35000,,,2," + engine + ",,,,,,,,,,\n");
  EXPECT_EQ(e.substr(0, 4), "2:6 ") << e;
  e = ErrorOf([&] { db.WithText("typecode,wing_area_m2\nXT22,100\n", "", "user.csv", "engines.csv"); });
  EXPECT_NE(e.find("missing column 'aspect_ratio'"), std::string::npos) << e;
  e = ErrorOf([&] { db.WithText("", std::string(kEnginesHeader) + "X1,y,5,-3,,,,,,,\n", "user.csv", "e.csv"); });
  EXPECT_NE(e.find("e.csv:2:4:"), std::string::npos) << e;
}

TEST(AircraftDatabaseOverlay, AMissingFileIsNoInput) {
  try {
    AircraftDatabase::Builtin().WithFiles("/nonexistent/aircraft.csv", "");
    FAIL() << "no error";
  } catch (const io::DataError& e) {
    EXPECT_EQ(e.kind(), io::ErrorKind::kNoInput);
  }
}

}  // namespace
}  // namespace ste::aircraft
