// Work shared over threads that the system may refuse.
//
//   std::atomic<int> next{0};
//   internal::RunOnThreads(4, [&] { for (int i = next++; i < n; i = next++) Do(i); });
//
// `work` runs on the calling thread and on up to `threads - 1` more. A thread
// the system refuses (a memory or process limit: std::system_error from
// std::thread) is not an error and never aborts the run: the threads already
// running do the rest, so `work` must pull its items from a shared counter
// until none is left. Results must not depend on which thread did an item.
#pragma once

#include <functional>

namespace ste::internal {

// @return the number of threads that ran `work` (at least 1: the caller).
int RunOnThreads(int threads, const std::function<void()>& work);

}  // namespace ste::internal
