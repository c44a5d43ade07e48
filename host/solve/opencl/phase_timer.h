// The device time of the hierarchical solve's phases (IterationStats), from the runtime's
// profiler, and the host time of its waits and growth, from the runtime's host totals.
#pragma once

#include "cl/runtime.h"
#include "solve/solution.h"
#include "util/clock.h"

namespace radiosity {

// Device seconds of every phase so far; an iteration's are the difference of two readings.
struct PhaseClock {
  double refine = 0.0, form_factors = 0.0, visibility = 0.0, gather = 0.0, push_pull = 0.0;

  static PhaseClock read(KernelProfiler& profiler);
  // The phases' seconds from `before` to this reading into `iteration`.
  void since(const PhaseClock& before, IterationStats& iteration) const;
};

// Each phase's seconds summed over the iterations of `stats` into `timings` (Solution's).
void add_phase_timings(const HierarchyStats& stats, std::map<std::string, double>& timings);

// Runs `call`, adding its host time to the runtime's host totals under `what`.
template <typename Call>
void host_timed(ClRuntime& runtime, const char* what, Call call) {
  const auto start = Clock::now();
  call();
  runtime.add_host_time(what, start, Clock::now());
}

// The host time the runtime has counted under `what`.
double host_seconds(const ClRuntime& runtime, const char* what);

}  // namespace radiosity
