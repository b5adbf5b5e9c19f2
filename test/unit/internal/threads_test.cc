// Work shared over threads that the system may refuse: with every new thread
// refused (a default stack size no memory limit allows), the calling thread
// does all the work, nothing aborts, and the results are the same.
#include "internal/threads.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "thread_limit.h"

namespace ste::internal {
namespace {

std::vector<int> Squares(int threads, int n, int* ran) {
  std::vector<int> out(n, -1);
  std::atomic<int> next{0};
  *ran = RunOnThreads(threads, [&] {
    for (int i = next++; i < n; i = next++) out[i] = i * i;
  });
  return out;
}

TEST(RunOnThreads, EveryItemIsDoneOnceWithTheThreadsGiven) {
  int ran = 0;
  const std::vector<int> v = Squares(4, 1000, &ran);
  EXPECT_EQ(ran, 4);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(v[i], i * i) << i;
}

TEST(RunOnThreads, RefusedThreadsLeaveTheWorkToTheCaller) {
  int ran_ok = 0;
  const std::vector<int> expected = Squares(4, 1000, &ran_ok);
  int ran = 0;
  std::vector<int> v;
  {
    test::RefuseNewThreads refuse;
    if (!refuse.ok()) GTEST_SKIP() << "cannot set the default thread stack size here";
    v = Squares(4, 1000, &ran);
  }
  EXPECT_EQ(ran, 1);  // only the caller
  EXPECT_EQ(v, expected);
}

}  // namespace
}  // namespace ste::internal
