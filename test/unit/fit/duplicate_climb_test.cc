// One climb given twice (a full-flight file and the climb file cut from it, or a
// copy of a file) is counted once: the same icao24 and overlapping windows make a
// duplicate, and so does identical content with or without icao24; other aircraft,
// disjoint windows or a missing icao24 with other content do not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

trajectory::FlightSeries WithAltitudes(trajectory::FlightSeries f, double climb_mps) {
  for (double t : f.time_s) f.altitude_obs_m.push_back(1000.0 + climb_mps * t);
  return f;
}

TEST(DuplicateClimb, IdenticalContentWithoutIcao24) {
  const auto a = WithAltitudes(Window("", 1000, 200), 10.0);
  EXPECT_TRUE(SameClimbContent(a, a));
  EXPECT_TRUE(DuplicateClimb(a, a));
  // A copy that names an aircraft while the original does not is still the same climb.
  EXPECT_TRUE(DuplicateClimb(a, WithAltitudes(Window("3944e4", 1000, 200), 10.0)));
  // Other altitudes, another start or another length: different climbs.
  EXPECT_FALSE(DuplicateClimb(a, WithAltitudes(Window("", 1000, 200), 11.0)));
  EXPECT_FALSE(DuplicateClimb(a, WithAltitudes(Window("", 1001, 200), 10.0)));
  EXPECT_FALSE(DuplicateClimb(a, WithAltitudes(Window("", 1000, 199), 10.0)));
}

TEST(DuplicateClimb, LoadFlightsSkipsCopiesWithoutIcao24) {
  // Copies of one climb under other names, the icao24 column removed.
  const std::string src = test::SourcePath("data/examples/A319_3944e4_202110071409_climb.csv");
  std::ifstream in(src);
  std::string header, line, text;
  std::getline(in, header);
  const auto without_icao24 = [](const std::string& l) {  // the second column
    const size_t a = l.find(','), b = l.find(',', a + 1);
    return l.substr(0, a) + l.substr(b);
  };
  text = without_icao24(header) + "\n";
  while (std::getline(in, line))
    if (!line.empty()) text += without_icao24(line) + "\n";
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "ste_duplicate_copies";
  std::filesystem::create_directories(dir);
  FitRequest req;
  for (int i = 0; i < 3; ++i) {
    const std::string p = (dir / ("copy" + std::to_string(i) + ".csv")).string();
    std::ofstream(p) << text;
    req.inputs.push_back(p);
  }
  const LoadResult r = LoadFlights(req);
  ASSERT_EQ(r.flights.size(), 3u);
  EXPECT_TRUE(r.flights[0].usable) << r.flights[0].error;
  EXPECT_TRUE(r.flights[0].series.icao24.empty());
  for (int i = 1; i < 3; ++i) {
    EXPECT_FALSE(r.flights[i].usable);
    EXPECT_NE(r.flights[i].error.find("identical timestamps and altitudes"), std::string::npos) << r.flights[i].error;
  }
}

}  // namespace
}  // namespace ste::fit
