#include "ste/io/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ste::io {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kDefaultLineInterval_s = 10.0;
constexpr double kLineStep = 0.1;  // a plain line at most every 10 % of the stage

// STE_PROGRESS_SECONDS, if it holds a non-negative number.
double LineInterval() {
  const char* env = std::getenv("STE_PROGRESS_SECONDS");
  if (!env || !*env) return kDefaultLineInterval_s;
  char* end = nullptr;
  const double v = std::strtod(env, &end);
  return (end && *end == '\0' && std::isfinite(v) && v >= 0) ? v : kDefaultLineInterval_s;
}

std::string Percent(double fraction) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%d %%", static_cast<int>(std::floor(100.0 * fraction + 1e-9)));
  return buf;
}

}  // namespace

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  char buf[32];
  if (seconds < 60) {
    std::snprintf(buf, sizeof buf, "%.1f s", seconds);
  } else if (seconds < 3600) {
    const long s = std::lround(seconds);
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", s / 60, s % 60);
  } else {
    const long m = std::lround(seconds / 60);
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", m / 60, m % 60);
  }
  return buf;
}

double EstimateRemaining(double elapsed_s, double fraction) {
  if (!(fraction > 0) || !std::isfinite(elapsed_s)) return NAN;
  if (fraction >= 1) return 0.0;
  return elapsed_s * (1.0 - fraction) / fraction;
}

ProgressBar::ProgressBar(std::string label, int entries, ProgressMode mode)
    : label_(std::move(label)),
      mode_(mode == ProgressMode::kAuto ? (::isatty(STDERR_FILENO) ? ProgressMode::kTerminal : ProgressMode::kLines)
                                        : mode),
      line_interval_s_(LineInterval()),
      done_(std::max(entries, 0), 0),
      total_(std::max(entries, 0), 0),
      phase_(std::max(entries, 0)),
      start_(Clock::now()) {}

ProgressBar::~ProgressBar() { Finish(); }

double ProgressBar::Fraction() const {
  // Entries not started yet count with the largest total seen.
  int known = 0;
  for (int t : total_) known = std::max(known, t);
  if (known <= 0) return 0.0;
  double done = 0, total = 0;
  for (size_t i = 0; i < done_.size(); ++i) {
    const int t = total_[i] > 0 ? total_[i] : known;
    done += std::min(done_[i], t);
    total += t;
  }
  return total > 0 ? done / total : 0.0;
}

std::string ProgressBar::Text(double elapsed_s, bool with_eta) const {
  const double f = Fraction();
  std::string s = label_ + ": " + Percent(f);
  if (done_.size() > 1) {
    for (size_t i = 0; i < done_.size(); ++i) {
      const int pct = total_[i] > 0 ? static_cast<int>(100.0 * done_[i] / total_[i]) : 0;
      char buf[64];
      std::snprintf(buf, sizeof buf, " [%zu %s %d %%]", i + 1, phase_[i].empty() ? "-" : phase_[i].c_str(), pct);
      s += buf;
    }
  } else if (done_.size() == 1 && !phase_[0].empty()) {
    s += " (" + phase_[0] + ")";
  }
  s += ", elapsed " + FormatDuration(elapsed_s);
  if (with_eta) {
    const double left = EstimateRemaining(elapsed_s, f);
    s += ", ETA " + (std::isfinite(left) ? FormatDuration(left) : std::string("unknown"));
  }
  return s;
}

void ProgressBar::Emit(const std::string& text, bool final_line) {
  if (mode_ == ProgressMode::kTerminal) {
    // Carriage return, the text, then clear what a longer previous line left.
    std::fputs(("\r" + text + "\x1b[K" + (final_line ? "\n" : "")).c_str(), stderr);
  } else {
    std::fputs((text + "\n").c_str(), stderr);
  }
  std::fflush(stderr);
}

void ProgressBar::Update(int entry, int done, int total, const std::string& phase) {
  if ((mode_ == ProgressMode::kOff && !observer_) || entry < 0 || entry >= static_cast<int>(done_.size())) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  done_[entry] = done;
  total_[entry] = total;
  phase_[entry] = phase;
  if (observer_) {
    const double f = Fraction();
    if (f - last_observed_fraction_ >= 0.01) {
      last_observed_fraction_ = f;
      observer_(label_, f, false);
    }
  }
  if (mode_ == ProgressMode::kOff) return;
  const auto now = Clock::now();
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  if (mode_ == ProgressMode::kTerminal) {
    if (now - last_draw_ < std::chrono::milliseconds(200) && done < total) return;
    last_draw_ = now;
    Emit(Text(elapsed_s, true), false);
    return;
  }
  const double f = Fraction();
  const double since_line_s =
      last_draw_ == Clock::time_point{} ? elapsed_s : std::chrono::duration<double>(now - last_draw_).count();
  if (f >= 1.0 || f - last_line_fraction_ < kLineStep - 1e-12 || since_line_s < line_interval_s_) return;
  last_draw_ = now;
  last_line_fraction_ = f;
  Emit(Text(elapsed_s, true), false);
}

void ProgressBar::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (observer_) observer_(label_, Fraction(), true);
  if (mode_ == ProgressMode::kOff) return;
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
  // A finished stage has no ETA; a stopped one keeps it (how far it was from the end).
  Emit(Text(elapsed_s, Fraction() < 1.0), true);
}

}  // namespace ste::io
