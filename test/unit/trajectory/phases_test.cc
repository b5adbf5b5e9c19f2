// SegmentPhases: a synthetic whole flight with known phase boundaries (with the
// spikes of ADS-B vertical rates), the rules that keep short spells from
// splitting a phase, and three real whole flights against crossings found
// independently when the samples were prepared (test/data/real/manifest.csv,
// data/README.md).
#include "ste/trajectory/phases.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ste/io/trajectory_csv.h"
#include "ste/units.h"
#include "test_util.h"

namespace ste::trajectory {
namespace {

using units::kFoot_m;
using units::kFootPerMinute_mps;
using units::kKnot_mps;

// Appends `seconds` of 1 Hz rows from altitude h0 at vertical speed vs (ft, ft/min).
void Fly(RawTrajectory* r, double seconds, double h0_ft, double vs_fpm, double gs_kt) {
  const double t0 = r->time_s.empty() ? 0.0 : r->time_s.back() + 1;
  for (int i = 0; i < static_cast<int>(seconds); ++i) {
    r->time_s.push_back(t0 + i);
    r->altitude_m.push_back((h0_ft + vs_fpm * i / 60.0) * kFoot_m);
    r->vertical_rate_mps.push_back(vs_fpm * kFootPerMinute_mps);
    r->groundspeed_mps.push_back(gs_kt * kKnot_mps);
  }
}

std::vector<FlightPhase> Phases(const std::vector<PhaseSegment>& s) {
  std::vector<FlightPhase> p;
  for (const auto& x : s) p.push_back(x.phase);
  return p;
}

std::string Names(const std::vector<PhaseSegment>& s) {
  std::string out;
  for (const auto& x : s) out += std::string(out.empty() ? "" : " ") + ToString(x.phase);
  return out;
}

// Taxi, a climb at 2,000 ft/min with a 2-minute level-off at 12,000 ft, 30 min
// of cruise at 35,000 ft, a descent at 2,000 ft/min, taxi.
RawTrajectory WholeFlight() {
  RawTrajectory r;
  Fly(&r, 120, 0, 0, 15);             // ground
  Fly(&r, 360, 0, 2000, 250);         // 0 -> 12,000 ft: crosses 3,000 ft at t = 210 s, 10,000 ft at 420 s
  Fly(&r, 120, 12000, 0, 280);        // level-off
  Fly(&r, 690, 12000, 2000, 300);     // 12,000 -> 35,000 ft
  Fly(&r, 1800, 35000, 0, 450);       // cruise
  Fly(&r, 1050, 35000, -2000, 300);   // 35,000 -> 0 ft: 10,000 ft 750 s in, 3,000 ft 960 s in
  Fly(&r, 120, 0, 0, 15);             // ground
  // ADS-B's single wild reports of the vertical rate.
  for (size_t i = 200; i < r.time_s.size(); i += 97) r.vertical_rate_mps[i] = (i % 2 ? 6000 : -6000) * kFootPerMinute_mps;
  return r;
}

TEST(SegmentPhases, AWholeFlightInItsPhases) {
  const RawTrajectory r = WholeFlight();
  const std::vector<PhaseSegment> s = SegmentPhases(r);
  const std::vector<FlightPhase> expected = {
      FlightPhase::kGround,    FlightPhase::kInitialClimb, FlightPhase::kClimb,      FlightPhase::kClimbHigh,
      FlightPhase::kLevel,     FlightPhase::kClimbHigh,    FlightPhase::kCruise,     FlightPhase::kDescent,
      FlightPhase::kDescentLow, FlightPhase::kApproach,    FlightPhase::kGround};
  ASSERT_EQ(Phases(s), expected) << Names(s);
  // The climb window of the paper: 3,000 -> 10,000 ft at 120 + 90 s and 120 + 300 s.
  EXPECT_NEAR(s[2].start_s, 210, 2);
  EXPECT_NEAR(s[2].end_s, 419, 2);
  // The level-off and the cruise, within the smoothing window of their true ends.
  EXPECT_NEAR(s[4].start_s, 480, 31);
  EXPECT_NEAR(s[4].end_s, 600, 31);
  EXPECT_NEAR(s[6].start_s, 1290, 31);
  EXPECT_NEAR(s[6].end_s, 3090, 31);
  // The descent bands: 10,000 ft at 3090 + 750 s, 3,000 ft at 3090 + 960 s.
  EXPECT_NEAR(s[7].end_s, 3840, 2);
  EXPECT_NEAR(s[8].end_s, 4050, 2);
  // The segments cover the rows in order, without gaps or overlaps.
  EXPECT_EQ(s.front().begin, 0u);
  EXPECT_EQ(s.back().end, r.time_s.size());
  for (size_t i = 1; i < s.size(); ++i) EXPECT_EQ(s[i].begin, s[i - 1].end) << i;
}

TEST(SegmentPhases, ShortSpellsDoNotSplitAPhase) {
  RawTrajectory r;
  Fly(&r, 300, 4000, 2000, 250);
  Fly(&r, 30, 14000, 0, 250);  // 30 s level: below the minimum phase duration
  Fly(&r, 300, 14000, 2000, 250);
  const std::vector<PhaseSegment> s = SegmentPhases(r);
  ASSERT_EQ(Phases(s), (std::vector<FlightPhase>{FlightPhase::kClimb, FlightPhase::kClimbHigh})) << Names(s);
  // A level run below 80 % of the highest level flight, or shorter than 5 min, is a level-off.
  RawTrajectory low;
  Fly(&low, 600, 5000, 0, 250);
  Fly(&low, 300, 5000, 2000, 250);
  Fly(&low, 400, 15000, 0, 250);
  const std::vector<PhaseSegment> l = SegmentPhases(low);
  ASSERT_EQ(Phases(l), (std::vector<FlightPhase>{FlightPhase::kLevel, FlightPhase::kClimb, FlightPhase::kClimbHigh,
                                                 FlightPhase::kCruise}))
      << Names(l);
  PhaseOptions o;
  o.min_cruise_duration_s = 600;
  EXPECT_EQ(SegmentPhases(low, o).back().phase, FlightPhase::kLevel);
}

TEST(SegmentPhases, WithoutAVerticalRateTheAltitudeGivesIt) {
  RawTrajectory r = WholeFlight();
  r.vertical_rate_mps.clear();
  EXPECT_EQ(SegmentPhases(r).size(), 11u) << Names(SegmentPhases(r));
  EXPECT_TRUE(SegmentPhases(RawTrajectory{}).empty());
  // Times out of order (which the reader never leaves) still give segments
  // that cover the rows, not a read outside them.
  RawTrajectory shuffled = WholeFlight();
  std::swap(shuffled.time_s[10], shuffled.time_s[4000]);
  shuffled.altitude_m[20] = kMissing;
  const std::vector<PhaseSegment> s = SegmentPhases(shuffled);
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.back().end, shuffled.time_s.size());
}

// The climb through 3,000-10,000 ft of the real whole flights is where the
// sample preparation found it: the B744 (10 s rows, a long low-level flight
// over Sydney before) at 06:02:50-06:06:10 UTC, the manifest's crossing.
TEST(SegmentPhases, RealWholeFlightsFindTheClimbWindow) {
  const RawTrajectory b744 = io::ReadTrajectoryCsv(test::SourcePath("test/data/real/B744_7c4779_202007220528_full.csv"));
  const std::vector<PhaseSegment> s = SegmentPhases(b744);
  const double start = 1595397770;  // 2020-07-22 06:02:50 UTC
  const double end = 1595397970;    // 06:06:10
  int windows = 0;
  for (const PhaseSegment& p : s)
    if (p.phase == FlightPhase::kClimb && p.duration_s() > 120) {
      ++windows;
      EXPECT_NEAR(p.start_s, start, 20) << Names(s);
      EXPECT_NEAR(p.end_s, end, 20) << Names(s);
    }
  EXPECT_EQ(windows, 1) << Names(s);
  EXPECT_EQ(s.back().end, b744.time_s.size());
  for (size_t i = 1; i < s.size(); ++i) EXPECT_EQ(s[i].begin, s[i - 1].end);
}

// The A320 recorder flight, taxi to taxi at 1 Hz: its phases in the order it
// flew them, the climb through 3,000-10,000 ft where the recorder's own
// altitude crosses them (16:22:44-16:25:59 UTC, ../data/README.md), and one
// cruise at 33,000 ft of more than an hour.
TEST(SegmentPhases, TheRecorderFlightTaxiToTaxi) {
  const RawTrajectory qar = io::ReadTrajectoryCsv(test::SourcePath("data/recorder/A320_qar2023_full.csv.gz"));
  const std::vector<PhaseSegment> s = SegmentPhases(qar);
  ASSERT_GE(s.size(), 9u) << Names(s);
  EXPECT_EQ(s.front().phase, FlightPhase::kGround) << Names(s);
  EXPECT_EQ(s.back().phase, FlightPhase::kGround) << Names(s);
  int climbs = 0, cruises = 0, descents = 0;
  for (const PhaseSegment& p : s) {
    if (p.phase == FlightPhase::kClimb) {
      ++climbs;
      EXPECT_NEAR(p.start_s, 1680106964, 2);
      EXPECT_NEAR(p.end_s, 1680107159, 2);
    } else if (p.phase == FlightPhase::kCruise) {
      ++cruises;
      EXPECT_GT(p.duration_s(), 3600);
      EXPECT_NEAR(p.altitude_start_m / kFoot_m, 33000, 100);
    } else if (p.phase == FlightPhase::kDescent) {
      ++descents;
      EXPECT_NEAR(p.altitude_end_m / kFoot_m, 10000, 100);
    }
  }
  EXPECT_EQ(climbs, 1) << Names(s);
  EXPECT_EQ(cruises, 1) << Names(s);
  EXPECT_EQ(descents, 1) << Names(s);
}

// The B738's day of experience flights (1 s rows, step climbs with level-offs):
// every climb through 3,000 ft, counted on the raw altitudes with a 500 ft
// hysteresis, is one passage from the initial climb into the climb.
TEST(SegmentPhases, RealStepClimbsAreEachFound) {
  const RawTrajectory b738 = io::ReadTrajectoryCsv(test::SourcePath("test/data/real/B738_484506_201805301521_full.csv"));
  int crossings = 0;
  bool below = true;
  for (double h : b738.altitude_m) {
    if (!std::isfinite(h)) continue;
    if (below && h >= 3000 * kFoot_m) {
      ++crossings;
      below = false;
    } else if (h < 2500 * kFoot_m) {
      below = true;
    }
  }
  const std::vector<PhaseSegment> s = SegmentPhases(b738);
  int passages = 0;
  for (size_t i = 1; i < s.size(); ++i)
    passages += s[i - 1].phase == FlightPhase::kInitialClimb && s[i].phase == FlightPhase::kClimb;
  EXPECT_GE(crossings, 6);
  EXPECT_EQ(passages, crossings) << Names(s);
}

}  // namespace
}  // namespace ste::trajectory
