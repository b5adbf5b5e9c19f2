// Regression tests for hostile inputs found by the CLI table (test/cli) and fuzzing (fuzz/):
// each input is inline, with the exact failure it must produce.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <string>

#include "ste/io/trajectory_csv.h"
#include "ste/trajectory/preprocess.h"
#include "ste/trajectory/smoothing.h"

namespace ste::trajectory {
namespace {

// A 1 s climb from 2,000 to 11,000 ft at 2,000 ft/min (270 rows); rows from `jump_at` on are
// shifted by `jump_s` seconds, and altitudes scaled by `alt_scale`.
std::string Climb(int jump_at = -1, long long jump_s = 0, double alt_scale = 1.0, int ms = 1) {
  std::string s = "timestamp,altitude,groundspeed,vertical_rate\n";
  for (int i = 0; i < 270; ++i) {
    const long long t = (1633616316LL + i + (jump_at >= 0 && i >= jump_at ? jump_s : 0)) * ms;
    s += std::to_string(t) + "," + std::to_string((2000.0 + i * 2000.0 / 60.0) * alt_scale) + "," +
         std::to_string(250 + i / 10) + ",2000\n";
  }
  return s;
}

std::string ErrorOf(const std::string& csv) {
  try {
    Preprocess(io::ReadTrajectoryCsvFromString(csv, "t.csv"));
  } catch (const io::DataError& e) {
    return e.what();
  }
  return "";
}

TEST(HostileInput, ReferenceClimbPreprocesses) { EXPECT_EQ(ErrorOf(Climb()), ""); }

// Before the fix a 1e9 s jump inside the climb made Preprocess allocate 1e9 grid points
// (15 GB, 71 s) and a larger one cast an out-of-range double to size_t.
TEST(HostileInput, TimestampJumpInsideClimbIsRefusedBeforeAllocating) {
  const std::string e = ErrorOf(Climb(100, 1000000000LL));
  EXPECT_NE(e.find("t.csv:"), std::string::npos) << e;
  EXPECT_NE(e.find("climb segment spans 1000000"), std::string::npos) << e;
  EXPECT_NE(e.find("limit 10000000"), std::string::npos) << e;
  const std::string e2 = ErrorOf(Climb(100, 4000000000000000000LL / 1000));  // 4e15 s: no UB in the cast
  EXPECT_NE(e2.find("climb segment spans"), std::string::npos) << e2;
}

TEST(HostileInput, TenHourGapStillCutsAndKeepsTheLongestPiece) {
  const FlightSeries s = Preprocess(io::ReadTrajectoryCsvFromString(Climb(150, 36000), "t.csv"));
  EXPECT_GT(s.size(), 100u);
  bool warned = false;
  for (const auto& w : s.warnings) warned |= w.find("segment cut at gaps") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(HostileInput, MetresLabelledFeetNamedInTheNoClimbError) {
  const std::string e = ErrorOf(Climb(-1, 0, 0.3048));
  EXPECT_NE(e.find("no climb through 3000-10000 ft"), std::string::npos) << e;
  EXPECT_NE(e.find("look like metres labelled as feet"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(Climb()).find("metres"), std::string::npos);
}

TEST(HostileInput, EpochMillisecondsReadAsSecondsGetAHint) {
  const std::string e = ErrorOf(Climb(-1, 0, 1.0, 1000));
  EXPECT_NE(e.find("milliseconds? (--unit timestamp=ms)"), std::string::npos) << e;
}

// std::nan("") is not a constant expression (clang rejects the old constexpr kMissing).
TEST(HostileInput, MissingIsQuietNaN) {
  static_assert(kMissing != kMissing, "kMissing must be NaN");
  EXPECT_TRUE(std::isnan(kMissing));
}

}  // namespace
}  // namespace ste::trajectory

namespace ste::trajectory {
namespace {

// Found by fuzz_preprocess (a timeout): a track of 7.4e11 deg made UnwrapAngles
// subtract 2 pi about 1e11 times. Now one remainder() per sample.
TEST(HostileInput, AbsurdTrackAngleUnwrapsInConstantTime) {
  std::string csv = "timestamp,altitude,groundspeed,vertical_rate,track\n";
  for (int i = 0; i < 270; ++i)
    csv += std::to_string(1633616316LL + i) + "," + std::to_string(2000.0 + i * 2000.0 / 60.0) + ",250,2000," +
           (i == 50 ? std::string("738948579159") : std::string("74.1")) + "\n";
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(ErrorOf(csv), "");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  const auto u = UnwrapAngles({0.1, 1e12, 0.2});
  for (double x : u) EXPECT_TRUE(std::isfinite(x));
  EXPECT_LE(std::fabs(u[1] - u[0]), 3.1416);
  EXPECT_LE(std::fabs(u[2] - u[1]), 3.1416);
}

// The physical domain of a transport aircraft in a climb, guarded at the data boundary. Before,
// a vertical rate of 1e9 ft/min, 0 K or 60 kt reached the model and the MAP "converged".
std::string WithColumn(const std::string& csv, const std::string& name, const std::function<std::string(int)>& value) {
  std::string out;
  size_t b = 0;
  for (int line = 0; b < csv.size(); ++line) {
    const size_t e = csv.find('\n', b);
    out += csv.substr(b, e - b) + "," + (line == 0 ? name : value(line - 1)) + "\n";
    b = e + 1;
  }
  return out;
}

TEST(HostileInput, TemperatureOutsideTheAtmosphereDropsTheRow) {
  const std::string csv = WithColumn(Climb(), "temperature", [](int i) { return i >= 100 && i < 104 ? "0" : "270"; });
  const FlightSeries s = Preprocess(io::ReadTrajectoryCsvFromString(csv, "t.csv"));
  EXPECT_EQ(s.dropped.CountOf("temperature out of range [173 K, 340 K]"), 4);
  const std::string all = WithColumn(Climb(), "temperature", [](int) { return "1e6"; });
  const std::string e = ErrorOf(all);
  EXPECT_NE(e.find("t.csv: no usable climb segment"), std::string::npos) << e;
  EXPECT_NE(e.find("dropped: 270 temperature out of range"), std::string::npos) << e;
}

TEST(HostileInput, VerticalRateBeyondAnyAircraftDropsTheRow) {
  std::string csv = Climb();
  csv = csv.substr(0, csv.find('\n') + 1);
  for (int i = 0; i < 270; ++i) {  // the reference climb with 1e9 ft/min reported on every row
    const long long t = 1633616316LL + i;
    csv += std::to_string(t) + "," + std::to_string(2000.0 + i * 2000.0 / 60.0) + ",250,1e9\n";
  }
  const std::string e = ErrorOf(csv);
  EXPECT_NE(e.find("dropped: 270 vertical rate out of range (+-15000 ft/min)"), std::string::npos) << e;
}

TEST(HostileInput, LiftCheckDropsStatesNoWingCanFly) {
  // The reference climb at 60 kt: for an A319 (122.6 m^2, OEW 40 t) C_L at OEW is about 6.
  std::string csv = "timestamp,altitude,groundspeed\n";
  for (int i = 0; i < 270; ++i)
    csv += std::to_string(1633616316LL + i) + "," + std::to_string(2000.0 + i * 2000.0 / 60.0) + ",60\n";
  const RawTrajectory raw = io::ReadTrajectoryCsvFromString(csv, "slow.csv");
  EXPECT_GT(Preprocess(raw).size(), 100u);  // without an aircraft there is no lift check
  PreprocessOptions o;
  o.lift_check_wing_area_m2 = 122.6;
  o.lift_check_min_mass_kg = 40000.0;
  try {
    Preprocess(raw, o);
    FAIL() << "60 kt accepted";
  } catch (const io::DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("slow.csv: no usable climb segment: 0 usable grid points"), std::string::npos) << m;
    EXPECT_NE(m.find("lift coefficient above 3 at OEW"), std::string::npos) << m;
  }
  // The same aircraft at 250 kt needs C_L of about 0.4 at OEW: nothing dropped.
  const FlightSeries ok = Preprocess(io::ReadTrajectoryCsvFromString(Climb(), "t.csv"), o);
  EXPECT_EQ(ok.dropped.Count(DropCode::kLiftBeyondAnyWing), 0);
}

TEST(HostileInput, ClimbWindowMustLieInTheAltitudeDomain) {
  PreprocessOptions o;
  o.climb_floor_ft = 45000;
  o.climb_ceiling_ft = 64000;
  std::string why;
  EXPECT_FALSE(o.Validate(&why));
  EXPECT_NE(why.find("[-1500, 51000] ft"), std::string::npos) << why;
  o.climb_ceiling_ft = 51000;
  EXPECT_TRUE(o.Validate(&why)) << why;
}

}  // namespace
}  // namespace ste::trajectory
