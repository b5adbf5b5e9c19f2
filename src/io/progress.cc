#include "ste/io/progress.h"

#include <unistd.h>

#include <cstdio>

namespace ste::io {

ProgressBar::ProgressBar(std::string label, int entries, bool force)
    : label_(std::move(label)), active_(force || ::isatty(STDERR_FILENO)), done_(entries, 0), total_(entries, 0),
      phase_(entries) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(int entry, int done, int total, const std::string& phase) {
  if (!active_ || entry < 0 || entry >= static_cast<int>(done_.size())) return;
  std::lock_guard<std::mutex> lock(mutex_);
  done_[entry] = done;
  total_[entry] = total;
  phase_[entry] = phase;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(200) && done < total) return;
  last_draw_ = now;
  Draw();
}

void ProgressBar::Draw() {
  std::string line = "\r" + label_ + ":";
  for (size_t i = 0; i < done_.size(); ++i) {
    const int pct = total_[i] > 0 ? static_cast<int>(100.0 * done_[i] / total_[i]) : 0;
    char buf[64];
    std::snprintf(buf, sizeof buf, " [%zu %s %3d%%]", i + 1, phase_[i].empty() ? "-" : phase_[i].c_str(), pct);
    line += buf;
  }
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!active_ || finished_) return;
  finished_ = true;
  Draw();
  std::fputs("\n", stderr);
  std::fflush(stderr);
}

}  // namespace ste::io
