// RecordedFuelUsed: the integral of a fuel-flow record against hand sums, its
// rules for missing readings and gaps, and the recorder flight's integrated
// flow against the same recorder's mass channel (gross weight from the fuel
// quantity, measured apart from the flowmeters).
#include "ste/trajectory/fuel_used.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ste/io/trajectory_csv.h"
#include "ste/trajectory/preprocess.h"
#include "test_util.h"

namespace ste::trajectory {
namespace {

RawTrajectory Record(const std::vector<double>& t, const std::vector<double>& ff) {
  RawTrajectory r;
  r.time_s = t;
  r.fuel_flow_kg_s = ff;
  return r;
}

TEST(RecordedFuelUsed, TrapezoidsTimesEngines) {
  // 0-10 s at 1 -> 2 kg/s: 15 kg; 10-12 s at 2 -> 2: 4 kg; per engine, two engines.
  const std::vector<double> used = RecordedFuelUsed(Record({0, 10, 12}, {1, 2, 2}), 2.0);
  ASSERT_EQ(used.size(), 3u);
  EXPECT_DOUBLE_EQ(used[0], 0.0);
  EXPECT_DOUBLE_EQ(used[1], 30.0);
  EXPECT_DOUBLE_EQ(used[2], 38.0);
}

TEST(RecordedFuelUsed, MissingReadingsAreBridgedInTime) {
  const double nan = kMissing;
  // Rows 0 and 1 have no reading (row 1 a negative flow): the integral starts at row 2.
  // Row 3 is missing too: 1/4 of the way from row 2 to row 4 in time.
  const std::vector<double> used = RecordedFuelUsed(Record({0, 1, 2, 3, 6}, {nan, -1, 1, nan, 1}), 1.0);
  EXPECT_TRUE(std::isnan(used[0]));
  EXPECT_TRUE(std::isnan(used[1]));
  EXPECT_DOUBLE_EQ(used[2], 0.0);
  EXPECT_DOUBLE_EQ(used[4], 4.0);
  EXPECT_DOUBLE_EQ(used[3], 1.0);
}

TEST(RecordedFuelUsed, AGapLongerThanTheLimitEndsTheIntegral) {
  const std::vector<double> used = RecordedFuelUsed(Record({0, 10, 100, 110}, {1, 1, 1, 1}), 1.0, 60.0);
  EXPECT_DOUBLE_EQ(used[1], 10.0);
  EXPECT_TRUE(std::isnan(used[2]));  // 90 s without a reading: the burn across it is unknown
  EXPECT_TRUE(std::isnan(used[3]));  // and stays unknown: the next phase cannot be tied by it
}

TEST(RecordedFuelUsed, NoColumnOrNoEnginesGivesNothing) {
  EXPECT_TRUE(RecordedFuelUsed(Record({0, 1}, {}), 2.0).empty());
  EXPECT_TRUE(RecordedFuelUsed(Record({0, 1}, {1, 1}), 0.0).empty());
}

// The recorder flight's fuelflow is per engine (data/README.md). Its mass
// channel falls by 4,354 kg from the climb through 3,000 ft (16:22:44 UTC) to
// 17:40:00 in the descent; the flowmeters of both engines must agree within
// what a fuel-quantity gauge is good for, 2 %. Read as the total, the flow
// gives half.
TEST(RecordedFuelUsed, RecorderFlowAgreesWithTheRecordedMass) {
  const RawTrajectory qar = io::ReadTrajectoryCsv(test::SourcePath("data/recorder/A320_qar2023_full.csv.gz"));
  const std::vector<double> used = RecordedFuelUsed(qar, 2.0);
  auto row = [&](double epoch_s) {
    size_t best = 0;
    for (size_t i = 0; i < qar.size(); ++i)
      if (std::fabs(qar.time_s[i] - epoch_s) < std::fabs(qar.time_s[best] - epoch_s)) best = i;
    return best;
  };
  const size_t a = row(1680106964.0), b = row(1680111600.0);  // 2023-03-29 16:22:44 and 17:40:00 UTC
  const double mass_drop = qar.mass_kg[a] - qar.mass_kg[b];
  EXPECT_GT(mass_drop, 4000.0);
  EXPECT_NEAR(used[b] - used[a], mass_drop, 0.02 * mass_drop);
  for (double u : used) EXPECT_TRUE(std::isfinite(u));  // the record has no gap over a minute
}

// Preprocessing carries the fuel used onto the grid only when told what the column holds.
TEST(RecordedFuelUsed, PreprocessCarriesItOnlyWithAConvention) {
  const RawTrajectory qar = io::ReadTrajectoryCsv(test::SourcePath("data/recorder/A320_qar2023_climb.csv"));
  PreprocessOptions unstated;
  EXPECT_TRUE(Preprocess(qar, unstated).fuel_used_obs_kg.empty());
  PreprocessOptions per_engine;
  per_engine.fuel_flow_engines = 2.0;
  const FlightSeries s = Preprocess(qar, per_engine);
  ASSERT_TRUE(HasRecordedFuel(s));
  const std::vector<double> used = RecordedFuelUsed(qar, 2.0);
  // Grid points fall on the file's 1 s rows: the series holds the file's integral there.
  size_t row = 0;
  while (qar.time_s[row] < s.t0_epoch_s - 1e-6) ++row;
  EXPECT_NEAR(s.fuel_used_obs_kg.front(), used[row], 1e-6);
  EXPECT_GT(s.fuel_used_obs_kg.back() - s.fuel_used_obs_kg.front(), 200.0);  // two engines near climb thrust
}

}  // namespace
}  // namespace ste::trajectory
