// Progress of a long stage on stderr (one entry per chain or task), with the
// elapsed time and an estimate of the time left.
//
// On a terminal the line is redrawn in place, at most every 0.2 s. When stderr
// is not a terminal (a log file, CI, a batch job) plain lines are written
// instead: one each time the stage has advanced by at least 10 % and at least
// STE_PROGRESS_SECONDS seconds (environment, default 10) have passed since the
// previous line, whichever comes later, and one when the stage finishes.
//
//   io::ProgressBar bar("ste_fit B744 sampling", 4);   // ProgressMode::kOff for --quiet
//   bar.Update(chain, iteration, total, "warmup");     // thread-safe
//   bar.Finish();
#pragma once

#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace ste::io {

enum class ProgressMode {
  kAuto,      // kTerminal when stderr is a terminal, else kLines
  kTerminal,  // one line redrawn in place
  kLines,     // periodic plain lines
  kOff,       // nothing
};

// Told the stage's label and the fraction done (0-1) as the stage advances (at
// most every 1 %) and once when it finishes: a program's own display of
// progress (the Python package's callback), whatever the bar's mode.
using ProgressObserver = std::function<void(const std::string& label, double fraction, bool finished)>;

class ProgressBar {
 public:
  ProgressBar(std::string label, int entries, ProgressMode mode = ProgressMode::kAuto);
  ~ProgressBar();
  // Entry `entry` (0-based) has done `done` of `total` units, in `phase` (shown
  // beside it; may be empty).
  void Update(int entry, int done, int total, const std::string& phase);
  // Draws the final state (a terminal line is ended; a plain line is written);
  // later calls do nothing.
  void Finish();
  // Also tells `observer` (called under the bar's lock, from the thread that updates).
  void Observe(ProgressObserver observer) { observer_ = std::move(observer); }
  bool active() const { return mode_ != ProgressMode::kOff; }
  ProgressMode mode() const { return mode_; }

 private:
  double Fraction() const;
  std::string Text(double elapsed_s, bool with_eta) const;
  void Emit(const std::string& text, bool final_line);
  std::string label_;
  ProgressMode mode_;
  double line_interval_s_;
  std::mutex mutex_;
  std::vector<int> done_, total_;
  std::vector<std::string> phase_;
  std::chrono::steady_clock::time_point start_, last_draw_{};
  double last_line_fraction_ = 0.0;
  ProgressObserver observer_;
  double last_observed_fraction_ = -1.0;
  bool finished_ = false;
};

// A duration for people: "8.3 s", "2 min 05 s", "1 h 02 min".
std::string FormatDuration(double seconds);

// Seconds left at `fraction` (0-1) of the work done after `elapsed_s`,
// assuming the rest goes at the same pace; NaN while nothing is done.
double EstimateRemaining(double elapsed_s, double fraction);

}  // namespace ste::io
