// Progress of long jobs on stderr, shared by both programs.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cmfm/progress.hpp"

namespace cli {

// Progress on stderr. On a terminal: a stage message for short steps, a bar for steps that
// report their fraction (assembly), and a running count with the elapsed time for steps of unknown
// length (eigensolver iterations), redrawn in place. Not on a terminal (a pipe, a log file, a test
// harness): plain lines, and only for a long job, once a stage has run for 5 s and then every 5 s,
// so that short runs leave stderr empty and a long one is seen to be alive.
// CMFM_PROGRESS_SECONDS=S sets that interval (its tests use 0: every step).
class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  Progress() : terminal_(isatty(STDERR_FILENO) != 0), log_interval_(log_interval()) {}
  void stage(const std::string& what) {
    stage_ = what;
    stage_start_ = Clock::now();
    last_draw_ = {};
    last_step_.clear();
    if (!terminal_)
      return;
    std::fprintf(stderr, "\r\033[K[cmfm] %s...", what.c_str());
    std::fflush(stderr);
  }
  /// For AssemblyOptions::progress and ModalOptions::progress.
  cmfm::ProgressCallback callback() {
    return [this](const char* step, double done, double total) { draw(step, done, total); };
  }
  ~Progress() {
    if (terminal_)
      std::fprintf(stderr, "\r\033[K");
  }

 private:
  static std::chrono::duration<double> log_interval() {
    const char* text = std::getenv("CMFM_PROGRESS_SECONDS");
    char* end = nullptr;
    const double seconds = text ? std::strtod(text, &end) : 5.0;
    return std::chrono::duration<double>(text && end != text && seconds >= 0 ? seconds : 5.0);
  }

  void draw(const char* step, double done, double total) {
    const Clock::time_point now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
    if (!terminal_) {
      if (now - stage_start_ < log_interval_ ||
          (last_draw_ != Clock::time_point{} && now - last_draw_ < log_interval_))
        return;
      last_draw_ = now;
      if (total > 0)
        std::fprintf(stderr, "[cmfm] %s: %s %.0f%%, %.1f s\n", stage_.c_str(), step,
                     100 * std::clamp(done / total, 0.0, 1.0), elapsed);
      else if (done > 0)
        std::fprintf(stderr, "[cmfm] %s: %s, %.0f solves, %.1f s\n", stage_.c_str(), step, done, elapsed);
      else
        std::fprintf(stderr, "[cmfm] %s: %s, %.1f s\n", stage_.c_str(), step, elapsed);
      std::fflush(stderr);
      return;
    }
    // At most 10 redraws per second, but a new step is always shown.
    if (step == last_step_ && now - last_draw_ < std::chrono::milliseconds(100))
      return;
    last_draw_ = now;
    last_step_ = step;
    if (total > 0) {
      constexpr int width = 30;
      const double fraction = std::clamp(done / total, 0.0, 1.0);
      const int filled = static_cast<int>(fraction * width);
      std::fprintf(stderr, "\r\033[K[cmfm] %s: %s [%s%s] %3.0f%% %.1f s", stage_.c_str(), step,
                   std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), 100 * fraction,
                   elapsed);
    } else if (done > 0) {
      std::fprintf(stderr, "\r\033[K[cmfm] %s: %s, %.0f solves, %.1f s", stage_.c_str(), step, done, elapsed);
    } else {
      std::fprintf(stderr, "\r\033[K[cmfm] %s: %s..., %.1f s", stage_.c_str(), step, elapsed);
    }
    std::fflush(stderr);
  }

  bool terminal_;
  std::chrono::duration<double> log_interval_;
  std::string stage_, last_step_;
  Clock::time_point stage_start_ = Clock::now(), last_draw_;
};

}  // namespace cli
