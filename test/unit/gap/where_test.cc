// The breakdown of the excess misfit, against hand-computed shares.
#include "ste/gap/where.h"

#include <gtest/gtest.h>

namespace ste::gap {
namespace {

StepMisfit Step(int flight, double drag, double vs, double alt_ft, double track_rate_degps) {
  StepMisfit s;
  s.flight = flight;
  s.sq[kDrag] = drag;
  s.sq[kVerticalRate] = vs;
  s.altitude_m = alt_ft * 0.3048;
  s.tas_mps = 130.0;
  s.track_rate_radps = track_rate_degps * 0.017453292519943295;
  return s;
}

const WhereEntry* Find(const std::vector<WhereEntry>& w, const std::string& dim, const std::string& range) {
  for (const auto& e : w)
    if (e.dimension == dim && e.range == range) return &e;
  return nullptr;
}

TEST(WhereIsTheGap, SharesOfTheExcessByDimension) {
  // Reference 0.5 per step (0.2 drag + 0.3 vertical rate). Steps 0-1: turning,
  // excess 2.5 each; steps 2-3: straight, excess 0.5 and 0.
  std::vector<StepMisfit> m = {Step(0, 1.0, 2.0, 4500, 3.0), Step(0, 1.0, 2.0, 4600, 3.0),
                               Step(1, 0.5, 0.5, 7200, 0.0), Step(1, 0.2, 0.3, 7300, 0.0)};
  std::array<double, kNumChannels> ref{};
  ref[kDrag] = 0.2;
  ref[kVerticalRate] = 0.3;
  const auto w = WhereIsTheGap(m, ref, {"a.csv", "b.csv"});
  const double total = 2.5 + 2.5 + 0.5 + 0.0;
  const WhereEntry* turning = Find(w, "manoeuvre", "turning");
  ASSERT_NE(turning, nullptr);
  EXPECT_NEAR(turning->share, 5.0 / total, 1e-12);
  EXPECT_NEAR(turning->step_share, 0.5, 1e-12);
  EXPECT_NEAR(Find(w, "altitude", "4000-5000 ft")->share, 5.0 / total, 1e-12);
  EXPECT_NEAR(Find(w, "flight", "b.csv")->share, 0.5 / total, 1e-12);
  // Channels: drag excess (0.8 + 0.8 + 0.3 + 0) / total, vertical rate (1.7 + 1.7 + 0.2 + 0) / total.
  EXPECT_NEAR(Find(w, "channel", "drag")->share, 1.9 / total, 1e-12);
  EXPECT_NEAR(Find(w, "channel", "vertical_rate")->share, 3.6 / total, 1e-12);
  // Most concentrated first: the turning steps (share 0.91 of the gap in 0.5 of the steps).
  EXPECT_GT(w.front().share - w.front().step_share, 0.4);
}

TEST(WhereIsTheGap, NothingToLocateWithoutExcess) {
  std::vector<StepMisfit> m = {Step(0, 0.1, 0.1, 4500, 0.0)};
  std::array<double, kNumChannels> ref{};
  ref[kDrag] = 0.5;
  EXPECT_TRUE(WhereIsTheGap(m, ref, {"a.csv"}).empty());
}

}  // namespace
}  // namespace ste::gap
