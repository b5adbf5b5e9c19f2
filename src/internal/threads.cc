// Work shared over threads that the system may refuse; see threads.h.
#include "internal/threads.h"

#include <system_error>
#include <thread>
#include <vector>

namespace ste::internal {

int RunOnThreads(int threads, const std::function<void()>& work) {
  std::vector<std::thread> pool;
  if (threads > 1) pool.reserve(static_cast<size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // no more threads to be had: those running (and this one) do the rest
    }
  }
  work();
  for (std::thread& t : pool) t.join();
  return 1 + static_cast<int>(pool.size());
}

}  // namespace ste::internal
