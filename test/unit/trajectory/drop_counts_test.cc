// DropCounts: counts by reason keep the code they were counted with, and
// Count(code) adds all reasons of a code.
#include "ste/trajectory/drop_counts.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace ste::trajectory {
namespace {

TEST(DropCounts, CountsByReasonAndByCode) {
  DropCounts d;
  EXPECT_TRUE(d.empty());
  d.Add(DropCode::kOutlier, "altitude spike (> 500 ft off running median)", 2);
  d.Add(DropCode::kOutlier, "TAS spike (> 30 kt off running median)");
  d.Add(DropCode::kMissingValue, "missing time");
  d.Add(DropCode::kMissingValue, "missing time");
  EXPECT_EQ(d.size(), 3u);
  EXPECT_EQ(d.CountOf("missing time"), 2);
  EXPECT_EQ(d.CountOf("no such reason"), 0);
  EXPECT_FALSE(d.Has("no such reason"));
  EXPECT_EQ(d.Count(DropCode::kOutlier), 3);
  EXPECT_EQ(d.Count(DropCode::kMissingValue), 2);
  EXPECT_EQ(d.Count(DropCode::kGridGap), 0);
}

TEST(DropCounts, EveryCodeHasItsOwnName) {
  std::set<std::string> names;
  for (int c = 0; c <= static_cast<int>(DropCode::kHighLiftDevices); ++c) {
    const std::string name = DropCodeName(static_cast<DropCode>(c));
    EXPECT_NE(name, "unknown") << c;
    EXPECT_TRUE(names.insert(name).second) << name;
  }
}

}  // namespace
}  // namespace ste::trajectory
