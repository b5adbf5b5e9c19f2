// Progress lines when stderr is not a terminal: every 10 % at most, each with
// the elapsed time and an ETA, and a last line when the stage ends; nothing off.
#include "ste/io/progress.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

namespace ste::io {
namespace {

// Runs f with stderr sent to a temporary file and returns what it wrote.
template <typename F>
std::string CaptureStderr(F f) {
  char path[] = "/tmp/ste_progress_XXXXXX";
  const int fd = mkstemp(path);
  std::fflush(stderr);
  const int saved = dup(STDERR_FILENO);
  dup2(fd, STDERR_FILENO);
  f();
  std::fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
  close(fd);
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  std::remove(path);
  return s.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

TEST(Progress, FormatDuration) {
  EXPECT_EQ(FormatDuration(8.34), "8.3 s");
  EXPECT_EQ(FormatDuration(125), "2 min 05 s");
  EXPECT_EQ(FormatDuration(3720), "1 h 02 min");
  EXPECT_EQ(FormatDuration(NAN), "?");
}

TEST(Progress, EstimateRemaining) {
  EXPECT_DOUBLE_EQ(EstimateRemaining(10, 0.25), 30);
  EXPECT_DOUBLE_EQ(EstimateRemaining(10, 1.0), 0);
  EXPECT_TRUE(std::isnan(EstimateRemaining(10, 0)));
}

TEST(Progress, PeriodicLinesWithElapsedAndEta) {
  setenv("STE_PROGRESS_SECONDS", "0", 1);  // no time floor: the 10 % rule alone
  const std::string out = CaptureStderr([] {
    ProgressBar bar("fit sampling", 2, ProgressMode::kLines);
    for (int i = 1; i <= 100; ++i)
      for (int c = 0; c < 2; ++c) bar.Update(c, i, 100, i <= 50 ? "warmup" : "sample");
    bar.Finish();
  });
  unsetenv("STE_PROGRESS_SECONDS");
  const auto lines = Lines(out);
  // 10 %, 20 %, ..., 90 % while running (not every update), then the end.
  ASSERT_EQ(lines.size(), 10u) << out;
  const std::regex running(R"(^fit sampling: (\d+) % \[1 (warmup|sample) \d+ %\] \[2 (warmup|sample) \d+ %\], elapsed [0-9.]+ s, ETA [0-9.]+ s$)");
  int last = 0;
  for (size_t i = 0; i + 1 < lines.size(); ++i) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(lines[i], m, running)) << lines[i];
    const int pct = std::stoi(m[1]);
    EXPECT_GE(pct - last, 10) << lines[i];
    last = pct;
  }
  EXPECT_TRUE(std::regex_match(lines.back(), std::regex(R"(^fit sampling: 100 % .*, elapsed [0-9.]+ s$)"))) << lines.back();
  EXPECT_EQ(out.find('\r'), std::string::npos);  // no terminal redraws in a log
}

TEST(Progress, TimeFloorHoldsLinesBack) {
  setenv("STE_PROGRESS_SECONDS", "3600", 1);
  const std::string out = CaptureStderr([] {
    ProgressBar bar("map", 1, ProgressMode::kLines);
    for (int i = 1; i <= 10; ++i) bar.Update(0, i, 10, "");
    bar.Finish();
  });
  unsetenv("STE_PROGRESS_SECONDS");
  const auto lines = Lines(out);
  ASSERT_EQ(lines.size(), 1u) << out;  // only the end
  EXPECT_NE(lines[0].find("map: 100 %, elapsed"), std::string::npos) << lines[0];
}

TEST(Progress, StoppedStageKeepsItsEta) {
  setenv("STE_PROGRESS_SECONDS", "3600", 1);
  const std::string out = CaptureStderr([] {
    ProgressBar bar("s", 1, ProgressMode::kLines);
    bar.Update(0, 40, 100, "warmup");
    bar.Finish();
  });
  unsetenv("STE_PROGRESS_SECONDS");
  EXPECT_NE(out.find("s: 40 % (warmup), elapsed"), std::string::npos) << out;
  EXPECT_NE(out.find("ETA"), std::string::npos) << out;
}

TEST(Progress, OffWritesNothing) {
  const std::string out = CaptureStderr([] {
    ProgressBar bar("quiet", 2, ProgressMode::kOff);
    for (int i = 1; i <= 100; ++i) bar.Update(0, i, 100, "warmup");
    bar.Finish();
  });
  EXPECT_EQ(out, "");
}

}  // namespace
}  // namespace ste::io
