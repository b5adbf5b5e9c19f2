// FormatTimestamp against the C library's gmtime (an independent calendar), and
// read back by ParseTimestamp.
#include <gtest/gtest.h>

#include <cmath>
#include <ctime>

#include "ste/io/trajectory_csv.h"

namespace ste::io {
namespace {

std::string ByGmtime(long long epoch_s, int ms) {
  const std::time_t t = static_cast<std::time_t>(epoch_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[48];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[64];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, ms);
  return out;
}

TEST(FormatTimestamp, AgreesWithGmtime) {
  // The epoch, a leap day, the end of a century non-leap year, before 1970, and a
  // date from the bundled examples.
  for (long long t : {0LL, 951782400LL, 951868799LL, 4107542400LL, -86400LL * 365 - 1, 1595395690LL}) {
    EXPECT_EQ(FormatTimestamp(static_cast<double>(t)), ByGmtime(t, 0)) << t;
  }
  for (long long t = -2000000000LL; t < 4000000000LL; t += 86399LL * 37 + 13)
    ASSERT_EQ(FormatTimestamp(static_cast<double>(t)), ByGmtime(t, 0)) << t;
}

TEST(FormatTimestamp, MillisecondsRoundedAndReadBack) {
  EXPECT_EQ(FormatTimestamp(1595395690.25), ByGmtime(1595395690LL, 250));
  EXPECT_EQ(FormatTimestamp(1595395690.9996), ByGmtime(1595395691LL, 0));
  double back = 0;
  ASSERT_TRUE(ParseTimestamp(FormatTimestamp(1595395690.125), &back));
  EXPECT_DOUBLE_EQ(back, 1595395690.125);
  EXPECT_EQ(FormatTimestamp(NAN), "");
}

}  // namespace
}  // namespace ste::io
