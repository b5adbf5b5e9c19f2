// A progress line on stderr for long runs (one entry per chain or task),
// redrawn at most every 0.2 s; silent when stderr is not a terminal.
//
//   io::ProgressBar bar("sampling", 4, /*force=*/false);
//   bar.Update(chain, iteration, total, "warmup");   // thread-safe
//   bar.Finish();
#pragma once

#include <chrono>
#include <mutex>
#include <string>
#include <vector>

namespace ste::io {

class ProgressBar {
 public:
  // force = true draws even when stderr is not a terminal (tests).
  ProgressBar(std::string label, int entries, bool force = false);
  ~ProgressBar();
  void Update(int entry, int done, int total, const std::string& phase);
  void Finish();
  bool active() const { return active_; }

 private:
  void Draw();
  std::string label_;
  bool active_;
  std::mutex mutex_;
  std::vector<int> done_, total_;
  std::vector<std::string> phase_;
  std::chrono::steady_clock::time_point last_draw_{};
  bool finished_ = false;
};

}  // namespace ste::io
