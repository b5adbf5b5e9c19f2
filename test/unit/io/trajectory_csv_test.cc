// Trajectory CSV reader: bundled examples, timestamp formats, broken files.
#include "ste/io/trajectory_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "test_util.h"

namespace ste::io {
namespace {

using trajectory::RawTrajectory;

// 2018-05-30 15:21:38 UTC by hand: 1970..2017 is 48 years with 12 leap days (1972..2016),
// 17532 days; Jan-Apr 2018 is 120 days, plus 29 -> 17681 days; 17681 * 86400 = 1527638400;
// 15:21:38 = 55298 s.
constexpr double kEpoch20180530_152138 = 1527693698.0;

const char kHeader[] = "timestamp,altitude,groundspeed,vertical_rate,track\n";

std::string Rows(int n, int t0 = 0) {
  std::string s;
  for (int i = 0; i < n; ++i)
    s += std::to_string(1527693698 + t0 + i) + "," + std::to_string(3000 + 50 * i) + ",250,3000,90\n";
  return s;
}

// Runs f, expects a DataError whose message contains `text`, with the given line/column.
void ExpectDataError(const std::function<void()>& f, const std::string& text, int line, int column,
                     ErrorKind kind = ErrorKind::kData) {
  try {
    f();
    ADD_FAILURE() << "no DataError; expected '" << text << "'";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    EXPECT_EQ(e.kind(), kind) << e.what();
  }
}

RawTrajectory Read(const std::string& text, const CsvReadOptions& o = {}) {
  return ReadTrajectoryCsvFromString(text, "t.csv", o);
}

size_t DataLines(const std::string& path) {
  std::ifstream in(path);
  std::string l;
  size_t n = 0;
  while (std::getline(in, l)) ++n;
  return n - 1;
}

// ------------------------------------------------------------------ good files

TEST(TrajectoryCsv, BundledExamplesParseWithAllRows) {
  struct Case { const char* file; const char* type; bool tas; };
  const Case cases[] = {
      {"B744_7c4779_202007220528_climb.csv", "B744", false}, {"B738_3964e2_202110071202_climb.csv", "B738", false},
      {"A319_3944e4_202110071409_climb.csv", "A319", false}, {"B77W_394a01_202110071303_climb.csv", "B77W", false},
      {"../recorder/A320_qar2023_climb.csv", "A320", true}, {"../recorder/A320_qar2023_climb_adsb.csv", "A320", false},
  };
  for (const auto& c : cases) {
    const std::string path = test::SourcePath(std::string("data/examples/") + c.file);
    const RawTrajectory raw = ReadTrajectoryCsv(path);
    SCOPED_TRACE(c.file);
    // These files have no duplicate, garbage or unsorted rows: nothing is dropped.
    EXPECT_EQ(raw.size(), DataLines(path));
    EXPECT_TRUE(raw.dropped.empty());
    EXPECT_EQ(raw.typecode, c.type);
    EXPECT_EQ(raw.altitude_m.size(), raw.size());
    EXPECT_EQ(raw.groundspeed_mps.size(), raw.size());
    EXPECT_EQ(raw.vertical_rate_mps.size(), raw.size());
    EXPECT_EQ(raw.tas_mps.size(), c.tas ? raw.size() : 0u);
    EXPECT_EQ(raw.mass_kg.size(), c.tas ? raw.size() : 0u);
    EXPECT_EQ(raw.line.front(), 2);
    EXPECT_EQ(raw.line.back(), static_cast<int>(raw.size()) + 1);
    for (size_t i = 1; i < raw.size(); ++i) ASSERT_GT(raw.time_s[i], raw.time_s[i - 1]);
  }
}

TEST(TrajectoryCsv, B744FirstRowUnits) {
  const RawTrajectory raw = ReadTrajectoryCsv(test::SourcePath("data/examples/B744_7c4779_202007220528_climb.csv"));
  ASSERT_EQ(raw.size(), 33u);
  // 2020-07-22 06:01:50 UTC: 1970..2019 = 18250 + 12 leap days; Jan-Jun 2020 = 182 days, +21.
  EXPECT_DOUBLE_EQ(raw.time_s[0], 18465.0 * 86400 + 6 * 3600 + 60 + 50);
  EXPECT_NEAR(raw.altitude_m[0], 365.76, 1e-9);         // 1200 ft
  EXPECT_NEAR(raw.groundspeed_mps[0], 114.206568, 1e-9);  // 222 kt
  EXPECT_NEAR(raw.vertical_rate_mps[0], -0.65024, 1e-12); // -128 ft/min
  EXPECT_NEAR(raw.track_rad[0], 168.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(raw.latitude_deg[0], -34.569626, 1e-12);
  EXPECT_EQ(raw.icao24, "7c4779");
  EXPECT_EQ(raw.callsign, "QFA7474");
  EXPECT_NEAR(raw.time_s[32] - raw.time_s[0], 320.0, 1e-9);  // 10 s grid
}

TEST(TrajectoryCsv, QarTasAndMass) {
  const RawTrajectory raw = ReadTrajectoryCsv(test::SourcePath("data/recorder/A320_qar2023_climb.csv"));
  EXPECT_NEAR(raw.tas_mps[0], 168.625215134849 * 0.514444, 1e-9);
  EXPECT_NEAR(raw.mass_kg[0], 69635.519241333, 1e-6);
  EXPECT_NEAR(raw.altitude_m[0], 856.984375 * 0.3048, 1e-9);
  EXPECT_NEAR(raw.fuel_flow_kg_s[0], 3720.26409139205 / 3600.0, 1e-12);  // kg/h by default
  EXPECT_TRUE(raw.track_rad.empty());
}

// Fuel flow in each unit a recorder export may use, and its second spelling.
TEST(TrajectoryCsv, FuelFlowUnitsAndAlias) {
  const std::string rows = "1,1000,250,3600\n2,1000,250,7200\n";
  EXPECT_DOUBLE_EQ(Read("timestamp,altitude,groundspeed,fuelflow\n" + rows).fuel_flow_kg_s[1], 2.0);
  EXPECT_DOUBLE_EQ(Read("timestamp,altitude,groundspeed,fuel_flow\n" + rows).fuel_flow_kg_s[0], 1.0);
  std::string why;
  for (const auto& [unit, kg_s] : std::vector<std::pair<std::string, double>>{
           {"kg/s", 3600.0}, {"lb/h", 3600.0 * 0.45359237 / 3600.0}, {"t/h", 1000.0}, {"kg/h", 1.0}}) {
    CsvReadOptions o;
    ASSERT_TRUE(o.AddUnitSpec("fuelflow=" + unit, &why)) << why;
    EXPECT_DOUBLE_EQ(Read("timestamp,altitude,groundspeed,fuelflow\n" + rows, o).fuel_flow_kg_s[0], kg_s) << unit;
  }
  CsvReadOptions bad;
  EXPECT_FALSE(bad.AddUnitSpec("fuelflow=gal/h", &why));  // a volume flow needs a density: not guessed
  CsvReadOptions mapped;
  ASSERT_TRUE(mapped.AddColumnSpec("fuelflow=FF_TOTAL", &why)) << why;
  EXPECT_DOUBLE_EQ(Read("timestamp,altitude,groundspeed,FF_TOTAL\n" + rows, mapped).fuel_flow_kg_s[1], 2.0);
}

// ------------------------------------------------------------------ timestamps

TEST(TrajectoryCsv, TimestampFormatsAgree) {
  const char* forms[] = {
      "2018-05-30 15:21:38+00:00", "2018-05-30T15:21:38Z",   "2018-05-30T17:21:38+02:00",
      "2018-05-30 10:21:38-05:00", "2018-05-30 17:21:38+0200", "2018-05-30 15:21:38",
      "1527693698",                "1527693698.0",           "2018-05-30 15:21:38.000+00:00",
  };
  for (const char* f : forms) {
    double t = 0;
    ASSERT_TRUE(ParseTimestamp(f, &t)) << f;
    EXPECT_DOUBLE_EQ(t, kEpoch20180530_152138) << f;
  }
  double t = 0;
  ASSERT_TRUE(ParseTimestamp("2018-05-30T15:21:38.250Z", &t));
  EXPECT_NEAR(t, kEpoch20180530_152138 + 0.25, 1e-6);
  ASSERT_TRUE(ParseTimestamp("1527693698.5", &t));
  EXPECT_DOUBLE_EQ(t, kEpoch20180530_152138 + 0.5);
  ASSERT_TRUE(ParseTimestamp("2016-02-29 00:00:00Z", &t));  // leap day
  EXPECT_DOUBLE_EQ(t, 1456704000.0);
  ASSERT_TRUE(ParseTimestamp("1970-01-01T00:00:00Z", &t));
  EXPECT_DOUBLE_EQ(t, 0.0);
  for (const char* bad : {"2018-02-30 00:00:00Z", "2018-13-01 00:00:00", "yesterday", "2018-05-30", "12:00:00",
                          "2018-05-30 25:00:00", "2018-05-30 15:21:38+2:00"})
    EXPECT_FALSE(ParseTimestamp(bad, &t)) << bad;
}

TEST(TrajectoryCsv, TimestampColumnInFile) {
  const RawTrajectory raw = Read(
      "timestamp,altitude,groundspeed\n"
      "2018-05-30T17:21:38+02:00,1000,200\n"
      "2018-05-30 15:21:39Z,1000,200\n"
      "1527693700.5,1000,200\n");
  ASSERT_EQ(raw.size(), 3u);
  EXPECT_DOUBLE_EQ(raw.time_s[0], kEpoch20180530_152138);
  EXPECT_DOUBLE_EQ(raw.time_s[1], kEpoch20180530_152138 + 1);
  EXPECT_DOUBLE_EQ(raw.time_s[2], kEpoch20180530_152138 + 2.5);
  CsvReadOptions ms;
  ms.units["timestamp"] = "ms";
  EXPECT_DOUBLE_EQ(Read("timestamp,altitude,groundspeed\n1527693698000,1,200\n", ms).time_s[0],
                   kEpoch20180530_152138);
}

// ------------------------------------------------------------------ robust CSV

TEST(TrajectoryCsv, BomCrlfQuotesSemicolons) {
  const RawTrajectory bom = Read("\xEF\xBB\xBFtimestamp,altitude,groundspeed\r\n1,1000,200\r\n2,1025,201\r\n\r\n\n");
  ASSERT_EQ(bom.size(), 2u);
  EXPECT_NEAR(bom.altitude_m[1], 1025 * 0.3048, 1e-12);
  EXPECT_EQ(bom.line[1], 3);

  const RawTrajectory q = Read(
      "timestamp,callsign,altitude,groundspeed,notes\n"
      "1,\"AB,C\",1000,200,\"say \"\"hi\"\", twice\"\n"
      "\"2\",\"AB,C\",\"1025\",200,\"multi\nline\"\n"
      "3,\"AB,C\",1050,200,x\n");
  // A trajectory record is one physical line: the quote left open at the end of line 3 makes
  // that row unterminated, and the rest of the cell on line 4 is a row of the wrong width.
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q.dropped.CountOf("unterminated quote"), 1);
  EXPECT_EQ(q.dropped.CountOf("wrong number of fields"), 1);
  EXPECT_EQ(q.callsign, "AB,C");
  EXPECT_EQ(q.line[1], 5);  // line numbers stay those of the file
  EXPECT_NEAR(q.altitude_m[1], 1050 * 0.3048, 1e-12);

  const RawTrajectory semi = Read("timestamp;altitude;groundspeed;track\n1;1000;200;90,5\n2;1025.5;200;91\n");
  ASSERT_EQ(semi.size(), 2u);
  EXPECT_NEAR(semi.track_rad[0], 90.5 * M_PI / 180, 1e-12);  // decimal comma with ';'
  EXPECT_NEAR(semi.altitude_m[1], 1025.5 * 0.3048, 1e-12);

  const RawTrajectory tab = Read("timestamp\taltitude\tgroundspeed\n1\t1000\t200\n");
  EXPECT_EQ(tab.size(), 1u);
}

TEST(TrajectoryCsv, ColumnOrderCaseAndAliases) {
  const RawTrajectory raw = Read(
      "Mach,ALTITUDE,tas,Timestamp,windspeed,winddirection,IAS,Heading,temperature\n"
      "0.5,1000,250,1,10,270,240,90,288.15\n");
  ASSERT_EQ(raw.size(), 1u);
  EXPECT_TRUE(raw.groundspeed_mps.empty());
  EXPECT_NEAR(raw.tas_mps[0], 250 * 0.514444, 1e-12);
  EXPECT_NEAR(raw.cas_mps[0], 240 * 0.514444, 1e-12);
  EXPECT_DOUBLE_EQ(raw.mach[0], 0.5);
  EXPECT_NEAR(raw.wind_speed_mps[0], 10 * 0.514444, 1e-12);
  EXPECT_NEAR(raw.wind_direction_rad[0], 1.5 * M_PI, 1e-12);
  EXPECT_NEAR(raw.heading_rad[0], 0.5 * M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(raw.temperature_K[0], 288.15);
  // Exact spelling wins over a case-insensitive match.
  const RawTrajectory both = Read("timestamp,altitude,groundspeed,TAS,tas\n1,1000,200,250,1\n");
  EXPECT_NEAR(both.tas_mps[0], 250 * 0.514444, 1e-12);
}

TEST(TrajectoryCsv, ColumnMapAndUnits) {
  CsvReadOptions o;
  std::string why;
  ASSERT_TRUE(o.AddColumnSpec("altitude=ALT_STD_M", &why)) << why;
  ASSERT_TRUE(o.AddColumnSpec("tas=TRUE_AIR_SPD", &why)) << why;
  ASSERT_TRUE(o.AddColumnSpec("timestamp=PLOT_DATE", &why)) << why;
  ASSERT_TRUE(o.AddUnitSpec("altitude=m", &why)) << why;
  ASSERT_TRUE(o.AddUnitSpec("tas=km/h", &why)) << why;
  ASSERT_TRUE(o.AddUnitSpec("vertical_rate=m/s", &why)) << why;
  ASSERT_TRUE(o.AddUnitSpec("temperature=degC", &why)) << why;
  const RawTrajectory raw =
      Read("PLOT_DATE,ALT_STD_M,TRUE_AIR_SPD,vertical_rate,temperature,altitude\n1,1000,360,5,15,99\n", o);
  EXPECT_DOUBLE_EQ(raw.altitude_m[0], 1000.0);
  EXPECT_DOUBLE_EQ(raw.tas_mps[0], 100.0);
  EXPECT_DOUBLE_EQ(raw.vertical_rate_mps[0], 5.0);
  EXPECT_DOUBLE_EQ(raw.temperature_K[0], 288.15);

  EXPECT_FALSE(o.AddColumnSpec("altitud=x", &why));
  EXPECT_NE(why.find("unknown column name 'altitud'"), std::string::npos) << why;
  EXPECT_FALSE(o.AddColumnSpec("altitude", &why));
  CsvReadOptions bad;
  EXPECT_FALSE(bad.AddUnitSpec("altitude=furlong", &why));
  EXPECT_NE(why.find("furlong"), std::string::npos) << why;
  EXPECT_THROW(Read("timestamp,altitude,groundspeed\n1,1,200\n", bad), std::invalid_argument);

  CsvReadOptions absent;
  absent.columns["altitude"] = "ALT";
  ExpectDataError([&] { Read("timestamp,altitude,groundspeed\n1,1,200\n", absent); },
                  "column 'ALT' (given for altitude) not found; columns found: timestamp, altitude, groundspeed", 1,
                  0);
}

// ------------------------------------------------------------------ broken files

TEST(TrajectoryCsv, EmptyHeaderOnlyBinary) {
  ExpectDataError([] { Read(""); }, "t.csv: empty file", 0, 0);
  ExpectDataError([] { Read("\n\n"); }, "t.csv:1: empty file or blank header line", 1, 0);
  ExpectDataError([] { Read(kHeader); }, "t.csv:1: header only: no data rows", 1, 0);
  ExpectDataError([] { Read(std::string(kHeader) + "\n\n"); }, "header only", 1, 0);
  ExpectDataError([] { Read(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16)); }, "t.csv:1: binary data", 1, 0);
  ExpectDataError([] { Read("time\xff\xfe,altitude\n1,2\n"); }, "binary data", 1, 0);
}

TEST(TrajectoryCsv, MissingAndDuplicatedColumns) {
  ExpectDataError([] { Read("timestamp,groundspeed,track\n1,200,90\n"); },
                  "t.csv:1: missing required column altitude; columns found: timestamp, groundspeed, track", 1, 0);
  ExpectDataError([] { Read("time,altitude\n1,200\n"); },
                  "missing required columns timestamp, a speed (groundspeed, TAS or CAS); columns found: time, altitude",
                  1, 0);
  ExpectDataError([] { Read("timestamp,altitude,groundspeed,altitude\n1,2,200,3\n"); },
                  "t.csv:1:4: duplicated column name 'altitude' (columns 2 and 4)", 1, 4);
  // Unnamed (pandas index) columns are not duplicates.
  EXPECT_EQ(Read(",timestamp,altitude,groundspeed,\n0,1,2,200,\n").size(), 1u);
}

TEST(TrajectoryCsv, NonNumericCells) {
  const RawTrajectory raw = Read(std::string(kHeader) +
                                 "1,1000,200,0,90\n"
                                 "2,abc,200,0,90\n"
                                 "3,1050,fast,0,90\n"
                                 "4,1075,200,up,north\n"
                                 "5,1100,200,0,90\n");
  ASSERT_EQ(raw.size(), 3u);
  EXPECT_EQ(raw.dropped.CountOf("non-numeric altitude"), 1);
  EXPECT_EQ(raw.dropped.CountOf("non-numeric groundspeed"), 1);
  EXPECT_EQ(raw.line, (std::vector<int>{2, 5, 6}));
  // Optional columns: the cell is missing, the row kept.
  EXPECT_TRUE(std::isnan(raw.vertical_rate_mps[1]));
  EXPECT_TRUE(std::isnan(raw.track_rad[1]));
  EXPECT_EQ(raw.bad_cells.at("non-numeric vertical_rate"), 1);
  EXPECT_EQ(raw.bad_cells.at("non-numeric track"), 1);

  ExpectDataError([] { Read(std::string(kHeader) + "1,high,200,0,90\n2,higher,200,0,90\n3,1000,fast,0,90\n"); },
                  "t.csv:2:2: no usable row; first problem: non-numeric altitude 'high' in column 2 (altitude)", 2, 2);
  ExpectDataError([] { Read("timestamp,altitude,groundspeed\nnoon,1000,200\n"); },
                  "t.csv:2:1: no usable row; first problem: invalid timestamp 'noon' in column 1 (timestamp)", 2, 1);
}

TEST(TrajectoryCsv, NanInfCells) {
  const RawTrajectory raw = Read(std::string(kHeader) +
                                 "1,NaN,200,nan,90\n"
                                 "2,1025,inf,-inf,90\n"
                                 "3,1050,200,,\n");
  ASSERT_EQ(raw.size(), 3u);  // kept: missing values are the preprocessor's business
  EXPECT_TRUE(std::isnan(raw.altitude_m[0]));
  EXPECT_TRUE(std::isnan(raw.groundspeed_mps[1]));
  EXPECT_TRUE(std::isnan(raw.vertical_rate_mps[0]));
  EXPECT_TRUE(std::isnan(raw.vertical_rate_mps[1]));
  EXPECT_TRUE(std::isnan(raw.track_rad[2]));  // empty cell
  EXPECT_EQ(raw.bad_cells.at("non-finite altitude"), 1);
  EXPECT_EQ(raw.bad_cells.at("non-finite groundspeed"), 1);
  EXPECT_EQ(raw.bad_cells.at("non-finite vertical_rate"), 2);
  EXPECT_EQ(raw.bad_cells.count("non-finite track"), 0u);
  EXPECT_TRUE(raw.dropped.empty());
}

TEST(TrajectoryCsv, TimeOrder) {
  ExpectDataError([] { Read(std::string(kHeader) + Rows(3) + "1527693699,3000,250,0,90\n"); },
                  "t.csv:5:1: timestamp goes backwards: '1527693699' is 1 s before the row on line 4", 5, 1);
  const RawTrajectory dup = Read(std::string(kHeader) + Rows(2) + "1527693699,9999,250,0,90\n" + Rows(1, 2));
  ASSERT_EQ(dup.size(), 3u);
  EXPECT_EQ(dup.dropped.CountOf("duplicate timestamp"), 1);
  EXPECT_NEAR(dup.altitude_m[1], 3050 * 0.3048, 1e-9);  // the first of the duplicates is kept
  EXPECT_EQ(dup.line, (std::vector<int>{2, 3, 5}));
}

TEST(TrajectoryCsv, MixedTypecodes) {
  const std::string h = "timestamp,typecode,altitude,groundspeed\n";
  EXPECT_EQ(Read(h + "1,,1000,200\n2,B738,1000,200\n3,,1000,200\n4,B738,1000,200\n").typecode, "B738");
  ExpectDataError([&] { Read(h + "1,B738,1000,200\n2,B738,1000,200\n3,A320,1000,200\n"); },
                  "t.csv:4:2: mixed aircraft types: typecode 'A320' here, 'B738' since line 2", 4, 2);
}

TEST(TrajectoryCsv, WrongFieldCountDropped) {
  const RawTrajectory raw = Read(std::string(kHeader) + Rows(2) + "1527693700,3100,250\n");
  EXPECT_EQ(raw.size(), 2u);
  EXPECT_EQ(raw.dropped.CountOf("wrong number of fields"), 1);
}

TEST(TrajectoryCsv, UnreadableFile) {
  ExpectDataError([] { ReadTrajectoryCsv("/nonexistent/dir/flight.csv"); }, "/nonexistent/dir/flight.csv: no such file",
                  0, 0, ErrorKind::kNoInput);
  ExpectDataError([] { ReadTrajectoryCsv(test::SourcePath("data/examples")); }, "is a directory", 0, 0, ErrorKind::kNoInput);
  // Unreadable by permission (skipped when running as root, who can read anything).
  const std::string p = std::filesystem::temp_directory_path() / "ste_io_unreadable.csv";
  { std::ofstream(p) << kHeader << Rows(1); }
  std::filesystem::permissions(p, std::filesystem::perms::none);
  std::ifstream probe(p);
  if (!probe) {
    ExpectDataError([&] { ReadTrajectoryCsv(p); }, "cannot open file", 0, 0, ErrorKind::kNoInput);
  }
  std::filesystem::remove(p);
}

TEST(TrajectoryCsv, RealFileWithoutGroundspeedValues) {
  // A321_394c0c has a groundspeed column with every cell empty: parsed, all NaN.
  const RawTrajectory raw =
      ReadTrajectoryCsv(test::SourcePath("test/data/real/A321_394c0c_202110071251_climb.csv"));
  ASSERT_EQ(raw.size(), 353u);
  for (double v : raw.groundspeed_mps) ASSERT_TRUE(std::isnan(v));
}

TEST(TrajectoryCsv, StreamsLargeInput) {
  // 200k rows through the stream reader (a 5M-row file behaves the same, only longer).
  std::string text = kHeader;
  text.reserve(200000 * 40);
  for (int i = 0; i < 200000; ++i) text += std::to_string(i) + ",3000,250,0,90\n";
  const RawTrajectory raw = Read(text);
  EXPECT_EQ(raw.size(), 200000u);
  EXPECT_EQ(raw.line.back(), 200001);
}

}  // namespace
}  // namespace ste::io

namespace ste::io {
namespace {

// A file whose only speed is CAS (or IAS) is a trajectory: the column is read
// in knots like the other speeds, and preprocessing turns it into TAS.
TEST(TrajectoryCsv, CasIsASpeedColumn) {
  for (const char* name : {"CAS", "IAS"}) {
    SCOPED_TRACE(name);
    const RawTrajectory raw = ReadTrajectoryCsvFromString(
        std::string("timestamp,altitude,") + name + ",vertical_rate\n0,3000,250,1500\n1,3025,251,1500\n", "c.csv", {});
    ASSERT_EQ(raw.size(), 2u);
    ASSERT_EQ(raw.cas_mps.size(), 2u);
    EXPECT_NEAR(raw.cas_mps[0], 250 * 0.514444, 1e-3);
    EXPECT_TRUE(raw.tas_mps.empty());
  }
}

}  // namespace
}  // namespace ste::io
