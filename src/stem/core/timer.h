#pragma once
// Wall-clock stopwatch for timing reports (never for decisions: planning must not depend on time).

#include <chrono>

namespace stem {

class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()) {}
  void restart() { start_ = Clock::now(); }
  /// Seconds since construction or the last restart().
  double elapsedSeconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  double elapsedMs() const { return 1e3 * elapsedSeconds(); }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace stem
