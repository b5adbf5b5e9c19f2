// Whole flights in the pipeline: --phases parsed and checked, a whole-flight
// file cut into one input per phase segment tied by its file, the climb taken
// without its level-offs, segment names with their phase, and the time-window
// segment of preprocessing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ste/fit/pipeline.h"
#include "ste/io/trajectory_csv.h"
#include "ste/io/trajectory_writer.h"
#include "ste/sim/whole_flight.h"
#include "ste/units.h"
#include "test_util.h"

namespace ste::fit {
namespace {
using trajectory::FlightPhase;

TEST(WholeFlight, PhasesAreParsedAndChecked) {
  std::vector<FlightPhase> p;
  std::string why;
  ASSERT_TRUE(ParsePhases("climb,descent", &p, &why)) << why;
  EXPECT_EQ(p, (std::vector<FlightPhase>{FlightPhase::kClimb, FlightPhase::kDescent}));
  ASSERT_TRUE(ParsePhases("descent-low,climb-high", &p, &why)) << why;
  EXPECT_EQ(p, (std::vector<FlightPhase>{FlightPhase::kDescentLow, FlightPhase::kClimbHigh}));
  for (const char* bad : {"", "cruise", "climb,climb", "climb,", "Climb", "approach"}) {
    std::vector<FlightPhase> q = {FlightPhase::kClimb};
    EXPECT_FALSE(ParsePhases(bad, &q, &why)) << bad;
    EXPECT_FALSE(why.empty());
    EXPECT_EQ(q.size(), 1u) << "left unchanged on an error";
  }
  // The cruise is refused with its reason.
  ASSERT_FALSE(ParsePhases("climb,cruise", &p, &why));
  EXPECT_NE(why.find("unknown setting"), std::string::npos) << why;
  FitRequest req;
  EXPECT_FALSE(req.whole_flight());
  req.phases = {FlightPhase::kDescent};
  EXPECT_TRUE(req.whole_flight());
}

TEST(WholeFlight, RecorderFlightGivesItsClimbAndDescentTiedByFile) {
  FitRequest req;
  req.inputs = {test::SourcePath("data/recorder/A320_qar2023_full.csv.gz")};
  req.phases = {FlightPhase::kClimb, FlightPhase::kDescent};
  const LoadResult loaded = LoadFlights(req);
  ASSERT_EQ(loaded.flights.size(), 2u);
  const trajectory::FlightSeries &c = loaded.flights[0].series, &d = loaded.flights[1].series;
  ASSERT_TRUE(loaded.flights[0].usable && loaded.flights[1].usable);
  EXPECT_EQ(c.phase, FlightPhase::kClimb);
  EXPECT_EQ(d.phase, FlightPhase::kDescent);
  EXPECT_EQ(c.flight_key, d.flight_key);
  EXPECT_FALSE(c.flight_key.empty());
  // The climb runs 3,000-10,000 ft, less its first points flown with flaps out
  // (the clean-configuration check); the descent from cruise (33,000 ft) down to 10,000 ft.
  EXPECT_GE(c.altitude_m.front() / units::kFoot_m, 2900);
  EXPECT_LT(c.altitude_m.front() / units::kFoot_m, 4500);
  EXPECT_GT(c.dropped.Count(trajectory::DropCode::kHighLiftDevices), 0);
  EXPECT_NEAR(c.altitude_m.back() / units::kFoot_m, 10000, 300);
  EXPECT_GT(d.altitude_m.front() / units::kFoot_m, 30000);
  EXPECT_NEAR(d.altitude_m.back() / units::kFoot_m, 10000, 500);
  EXPECT_GT(d.t0_epoch_s, c.t0_epoch_s + 3600);  // over an hour of cruise between
  // No climb-window warning for the descent's 400-plus kt.
  for (const std::string& w : d.warnings) EXPECT_EQ(w.find("absurd"), std::string::npos) << w;
}

TEST(WholeFlight, EveryClimbOfTheFlightWithoutItsLevelOffs) {
  // The B738 whole flight climbs through 3,000-10,000 ft six times: in
  // whole-flight mode its climb is every climbing run of at least 120 s or 3,000 ft, each
  // a series, none holding a level-off; the paper's window takes the first.
  FitRequest req;
  req.inputs = {test::SourcePath("test/data/real/B738_484506_201805301521_full.csv")};
  req.phases = {FlightPhase::kClimb, FlightPhase::kDescent};
  const LoadResult loaded = LoadFlights(req);
  int climbs = 0;
  for (const FlightInput& f : loaded.flights) {
    ASSERT_TRUE(f.usable) << f.error;
    if (f.phase != FlightPhase::kClimb) continue;
    ++climbs;
    const trajectory::FlightSeries& s = f.series;
    // The longest level spell (|VS| below 250 ft/min): shorter than the 60 s
    // a level-off must last to end a phase, plus the 30 s half-window of the
    // segmentation's median rate.
    double run = 0, longest = 0;
    for (double vs : s.vs_mps) {
      run = std::fabs(vs) < 250 * units::kFootPerMinute_mps ? run + s.dt_s : 0.0;
      longest = std::max(longest, run);
    }
    EXPECT_LT(longest, 90.0) << f.file << " " << s.t0_epoch_s;
  }
  EXPECT_GE(climbs, 2);
  // The paper's window takes the first of the climbs only.
  req.phases = {FlightPhase::kClimb};
  const LoadResult paper = LoadFlights(req);
  ASSERT_EQ(paper.flights.size(), 1u);
  EXPECT_LT(paper.flights[0].series.size(), [&] {
    size_t n = 0;
    for (const FlightInput& f : loaded.flights) n += f.phase == FlightPhase::kClimb ? f.series.size() : 0;
    return n;
  }());
}

// A light aircraft climbs through 3,000-10,000 ft in less than the 120 s a
// segment must otherwise last; spanning the window, its climb is still a series.
TEST(WholeFlight, ALightAircraftsFastClimbThroughTheWindowIsKept) {
  sim::SimOptions o;
  o.typecode = "A320";
  o.cd0 = 0.016;
  o.oswald_e = 0.85;
  o.mass_kg = 43000;  // near OEW
  o.seed = 28;
  const aircraft::AircraftSpec ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const sim::SimulatedFlight f = sim::SimulateWholeFlight(ac, o, sim::WholeFlightOptions());
  // The truth's own time through the window.
  double t3 = NAN, t10 = NAN;
  for (size_t i = 0; i < f.truth.time_s.size(); ++i) {
    const double ft = f.truth.altitude_m[i] / units::kFoot_m;
    if (std::isnan(t3) && ft >= 3000) t3 = f.truth.time_s[i];
    if (std::isnan(t10) && ft >= 10000) t10 = f.truth.time_s[i];
  }
  ASSERT_LT(t10 - t3, 120.0) << "not a fast climb: the test's premise";
  const std::string path = ::testing::TempDir() + "/ste_light_whole_flight.csv";
  io::WriteTrajectoryCsv(f.observed, path);
  FitRequest req;
  req.inputs = {path};
  req.phases = {FlightPhase::kClimb, FlightPhase::kDescent};
  const LoadResult loaded = LoadFlights(req);
  std::vector<FlightPhase> got;
  for (const FlightInput& in : loaded.flights) {
    ASSERT_TRUE(in.usable) << in.error;
    got.push_back(in.phase);
  }
  EXPECT_EQ(got, (std::vector<FlightPhase>{FlightPhase::kClimb, FlightPhase::kDescent}));
  const trajectory::FlightSeries& c = loaded.flights.front().series;
  EXPECT_GT((c.altitude_m.back() - c.altitude_m.front()) / units::kFoot_m, 5000);
  // Without the span rule the same climb is too short.
  req.min_segment_span_m = 1e9;
  const LoadResult strict = LoadFlights(req);
  ASSERT_EQ(strict.flights.size(), 1u);
  EXPECT_EQ(strict.flights.front().phase, FlightPhase::kDescent);
  std::remove(path.c_str());
}

TEST(WholeFlight, SeriesAreNamedByFileAndPhase) {
  EXPECT_EQ(FlightNames(std::vector<std::string>{"a/f.csv.gz", "a/f.csv.gz", "a/f.csv.gz"},
                        std::vector<std::string>{":climb", ":descent", ":descent"}),
            (std::vector<std::string>{"f:climb", "f:descent#2", "f:descent#3"}));
}

TEST(WholeFlight, TimeSegmentOfPreprocessing) {
  const trajectory::RawTrajectory raw =
      io::ReadTrajectoryCsv(test::SourcePath("data/recorder/A320_qar2023_full.csv.gz"));
  trajectory::PreprocessOptions po;
  std::string why;
  po.segment_start_s = raw.time_s[100];
  EXPECT_FALSE(po.Validate(&why));  // one end alone
  po.segment_end_s = raw.time_s[50];
  EXPECT_FALSE(po.Validate(&why));  // inverted
  // 17:00-17:10 UTC: level cruise at 33,000 ft, rows by time, no climb search.
  const double t0 = raw.time_s.front() - std::fmod(raw.time_s.front(), 86400.0) + 17 * 3600.0;
  po.segment_start_s = t0;
  po.segment_end_s = t0 + 600;
  po.segment_name = "cruise";
  ASSERT_TRUE(po.Validate(&why)) << why;
  const trajectory::FlightSeries s = trajectory::Preprocess(raw, po);
  EXPECT_NEAR(s.t0_epoch_s, t0, 1.0);
  EXPECT_NEAR(s.time_s.back(), 600, 1.0);
  EXPECT_NEAR(s.altitude_m[s.size() / 2] / units::kFoot_m, 33000, 100);
  // A window with no rows is a data error naming it.
  po.segment_start_s = raw.time_s.back() + 1000;
  po.segment_end_s = raw.time_s.back() + 2000;
  try {
    trajectory::Preprocess(raw, po);
    FAIL() << "no error";
  } catch (const io::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no usable rows in the cruise"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ste::fit
