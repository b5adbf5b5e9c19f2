// Regression tests for hostile inputs found by the CLI table (test/cli) and fuzzing (fuzz/):
// each input is inline, with the exact failure it must produce.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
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

}  // namespace
}  // namespace ste::trajectory
