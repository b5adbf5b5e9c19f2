// One climb given twice (a full-flight file and the climb file cut from it) is
// counted once: the same icao24 and overlapping windows make a duplicate; other
// aircraft, disjoint windows or a missing icao24 do not.
#include <gtest/gtest.h>

#include "ste/fit/pipeline.h"
#include "test_util.h"

namespace ste::fit {
namespace {

trajectory::FlightSeries Window(const std::string& icao24, double t0, double seconds) {
  trajectory::FlightSeries f;
  f.icao24 = icao24;
  f.t0_epoch_s = t0;
  for (double t = 0; t <= seconds; t += 1.0) f.time_s.push_back(t);
  return f;
}

TEST(DuplicateClimb, SameAircraftOverlappingWindows) {
  EXPECT_TRUE(DuplicateClimb(Window("7c4779", 1000, 200), Window("7C4779", 1050, 200)));   // 150 s of 200
  EXPECT_FALSE(DuplicateClimb(Window("7c4779", 1000, 200), Window("7c4779", 1150, 200)));  // 50 s of 200
  EXPECT_FALSE(DuplicateClimb(Window("7c4779", 1000, 200), Window("7c4780", 1000, 200)));
  EXPECT_FALSE(DuplicateClimb(Window("", 1000, 200), Window("", 1000, 200)));
  // A short window inside a long one (a climb inside a full flight).
  EXPECT_TRUE(DuplicateClimb(Window("abc", 0, 10000), Window("abc", 4000, 300)));
}

TEST(DuplicateClimb, LoadFlightsSkipsTheRepeatedClimb) {
  FitRequest req;
  req.inputs = {test::SourcePath("test/data/real/B744_7c4779_202007220528_climb.csv"),
                test::SourcePath("test/data/real/B744_7c4779_202007220528_full.csv")};
  const LoadResult a = LoadFlights(req);
  ASSERT_EQ(a.flights.size(), 2u);
  EXPECT_TRUE(a.flights[0].usable) << a.flights[0].error;
  EXPECT_FALSE(a.flights[1].usable);
  EXPECT_NE(a.flights[1].error.find("same climb as"), std::string::npos) << a.flights[1].error;
  EXPECT_NE(a.flights[1].error.find("B744_7c4779_202007220528_climb.csv"), std::string::npos);
  EXPECT_EQ(GroupByType(a).front().flight_indices.size(), 1u);

  req.keep_duplicates = true;
  const LoadResult b = LoadFlights(req);
  EXPECT_TRUE(b.flights[0].usable && b.flights[1].usable);
}

}  // namespace
}  // namespace ste::fit
