// CSV writer: text format checked by hand parsing, then a round trip through the project's reader.
#include "ste/io/trajectory_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/io/errors.h"
#include "ste/io/trajectory_csv.h"
#include "ste/sim/simulator.h"
#include "ste/units.h"

namespace ste::io {
namespace {

using units::kFoot_m;
using units::kKnot_mps;

struct TempDirCleaner {
  std::string dir;
  ~TempDirCleaner() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};
TempDirCleaner g_cleaner;

std::string TempDir() {
  const std::string d = (std::filesystem::temp_directory_path() / ("ste_sim_writer_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(d);
  g_cleaner.dir = d;
  return d;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') { out.push_back(cur); cur.clear(); } else { cur += c; }
  }
  out.push_back(cur);
  return out;
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> v;
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

sim::SimulatedFlight Flight(bool optional_columns) {
  sim::SimOptions o;
  o.typecode = "B744";
  o.cd0 = 0.021;
  o.oswald_e = 0.816;
  o.mass_kg = 280000;
  o.seed = 5;
  o.obs.tas = optional_columns;
  o.obs.temperature = optional_columns;
  o.obs.roll = optional_columns;
  if (optional_columns) o.effects.bank_rad = 20.0 * M_PI / 180.0;  // a turn, so that roll is not all 0
  return sim::SimulateClimb(aircraft::AircraftDatabase::Builtin().Find("B744"), o);
}

TEST(TrajectoryWriterTest, Formatting) {
  EXPECT_EQ(FormatIsoTimestamp(1527693698.0), "2018-05-30 15:21:38+00:00");
  EXPECT_EQ(FormatIsoTimestamp(1527693698.2, 3), "2018-05-30 15:21:38.200+00:00");
  EXPECT_EQ(FormatIsoTimestamp(951782400.0), "2000-02-29 00:00:00+00:00");  // leap day
  EXPECT_EQ(FormatIsoTimestamp(0.0), "1970-01-01 00:00:00+00:00");
  EXPECT_EQ(FormatCsvNumber(1250.0), "1250.0");
  EXPECT_EQ(FormatCsvNumber(-64.0), "-64.0");
  EXPECT_EQ(FormatCsvNumber(-0.0), "0.0");
  EXPECT_EQ(FormatCsvNumber(1249.9999999999998), "1250.0");
  EXPECT_EQ(FormatCsvNumber(52.3085795938), "52.3085795938");
  EXPECT_EQ(FormatCsvNumber(std::nan("")), "");
}

TEST(TrajectoryWriterTest, TextFormatMatchesTheInputFormat) {
  const sim::SimulatedFlight f = Flight(false);
  const std::string path = TempDir() + "/flight.csv";
  WriteTrajectoryCsv(f.observed, path);
  const auto lines = Lines(path);
  ASSERT_EQ(lines.size(), f.observed.size() + 1);
  EXPECT_EQ(lines[0], "timestamp,icao24,callsign,typecode,latitude,longitude,altitude,groundspeed,track,vertical_rate");
  const auto row = Split(lines[1]);
  ASSERT_EQ(row.size(), 10u);
  // 2018-05-30 15:21:38.000+00:00 (milliseconds because later rows have fractions).
  EXPECT_EQ(row[0].substr(0, 19), "2018-05-30 15:21:38");
  EXPECT_EQ(row[0].substr(row[0].size() - 6), "+00:00");
  EXPECT_EQ(row[1], f.observed.icao24);
  EXPECT_EQ(row[2], f.observed.callsign);
  EXPECT_EQ(row[3], "B744");
  // First altitude is the quantised truth in feet (noise 3 ft < 12.5 ft: 1500 ft exactly).
  EXPECT_EQ(row[6], "1500.0");
  EXPECT_DOUBLE_EQ(std::stod(row[6]), std::round(f.truth.altitude_m[0] / kFoot_m / 25) * 25);
  // Groundspeed in whole knots.
  const double gs = std::stod(row[7]);
  EXPECT_EQ(gs, std::round(gs));
  EXPECT_NEAR(gs, f.truth.groundspeed_mps[0] / kKnot_mps, 1.5);
  // Vertical rate in ft/min, multiple of 64.
  const double vr = std::stod(row[9]);
  EXPECT_EQ(std::fmod(vr, 64.0), 0.0);
  EXPECT_NEAR(vr, f.truth.hdot_mps[0] / units::kFootPerMinute_mps, 200);
  // Every row has all cells (no missing values by default).
  for (size_t i = 1; i < lines.size(); ++i) EXPECT_EQ(Split(lines[i]).size(), 10u) << lines[i];
}

TEST(TrajectoryWriterTest, OptionalColumnsAndMissingCells) {
  sim::SimulatedFlight f = Flight(true);
  f.observed.vertical_rate_mps[3] = std::nan("");
  const std::string path = TempDir() + "/flight_tas.csv";
  WriteTrajectoryCsv(f.observed, path);
  const auto lines = Lines(path);
  EXPECT_EQ(lines[0],
            "timestamp,icao24,callsign,typecode,latitude,longitude,altitude,groundspeed,track,vertical_rate,TAS,"
            "temperature,roll");
  const auto row = Split(lines[4]);
  ASSERT_EQ(row.size(), 13u);
  EXPECT_EQ(row[9], "");
  const double tas = std::stod(row[10]);
  EXPECT_EQ(tas, std::round(tas));
  const double temp = std::stod(row[11]);
  EXPECT_NEAR(temp, f.truth.temperature_K[0], 1.0);
  // Roll in degrees, on the 45/256 deg grid of Mode S, reaching the turn's 20 deg.
  double max_roll = 0.0;
  for (size_t i = 1; i < lines.size(); ++i) {
    const double roll = std::stod(Split(lines[i])[12]);
    EXPECT_NEAR(roll / (45.0 / 256.0), std::round(roll / (45.0 / 256.0)), 1e-6) << lines[i];
    max_roll = std::max(max_roll, roll);
  }
  EXPECT_NEAR(max_roll, 20.0, 45.0 / 512.0);
}

TEST(TrajectoryWriterTest, RoundTripThroughTheReader) {
  const sim::SimulatedFlight f = Flight(true);
  const std::string path = TempDir() + "/flight_rt.csv";
  WriteTrajectoryCsv(f.observed, path);
  const trajectory::RawTrajectory r = ReadTrajectoryCsv(path);
  const auto& o = f.observed;
  ASSERT_EQ(r.size(), o.size());
  EXPECT_EQ(r.typecode, o.typecode);
  EXPECT_EQ(r.icao24, o.icao24);
  EXPECT_EQ(r.callsign, o.callsign);
  ASSERT_EQ(r.tas_mps.size(), o.size());
  ASSERT_EQ(r.temperature_K.size(), o.size());
  ASSERT_EQ(r.roll_rad.size(), o.size());
  ASSERT_EQ(r.latitude_deg.size(), o.size());
  auto rel = [](double a, double b) { return std::fabs(a - b) <= 1e-11 * std::max(1.0, std::fabs(b)); };
  for (size_t i = 0; i < o.size(); ++i) {
    EXPECT_NEAR(r.time_s[i], o.time_s[i], 1e-6) << i;
    EXPECT_TRUE(rel(r.altitude_m[i], o.altitude_m[i])) << i << ": " << r.altitude_m[i] << " vs " << o.altitude_m[i];
    EXPECT_TRUE(rel(r.groundspeed_mps[i], o.groundspeed_mps[i])) << i;
    EXPECT_TRUE(rel(r.vertical_rate_mps[i], o.vertical_rate_mps[i])) << i;
    EXPECT_TRUE(rel(r.track_rad[i], o.track_rad[i])) << i;
    EXPECT_TRUE(rel(r.tas_mps[i], o.tas_mps[i])) << i;
    EXPECT_TRUE(rel(r.temperature_K[i], o.temperature_K[i])) << i;
    EXPECT_TRUE(rel(r.roll_rad[i], o.roll_rad[i])) << i;
    EXPECT_NEAR(r.latitude_deg[i], o.latitude_deg[i], 1e-9);
    EXPECT_NEAR(r.longitude_deg[i], o.longitude_deg[i], 1e-9);
    EXPECT_EQ(r.line[i], o.line[i]);
  }
  EXPECT_TRUE(r.dropped.empty());
}

TEST(TrajectoryWriterTest, UnwritablePathThrowsCantCreate) {
  const sim::SimulatedFlight f = Flight(false);
  try {
    WriteTrajectoryCsv(f.observed, "/nonexistent_dir_ste/x/flight.csv");
    ADD_FAILURE() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kCantCreate);
  }
  trajectory::RawTrajectory bad = f.observed;
  bad.altitude_m.pop_back();
  EXPECT_THROW(WriteTrajectoryCsv(bad, TempDir() + "/bad.csv"), std::invalid_argument);
}

}  // namespace
}  // namespace ste::io
