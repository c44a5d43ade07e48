// Wall-clock timing of the phases a run reports (timings_s, per-iteration seconds).
#pragma once

#include <chrono>

namespace radiosity {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace radiosity
