// KernelProfiler: device time per kernel from profiling events, summed over launches.
#include "cl/profiler.h"

namespace radiosity {

namespace {
// Bounds the memory held by events of long runs (progressive refinement launches per shot).
constexpr size_t kMaxPendingEvents = 4096;
}  // namespace

void KernelProfiler::record(const std::string& kernel, const cl::Event& event) {
  pending_.emplace_back(kernel, event);
  if (pending_.size() >= kMaxPendingEvents) collect();
}

void KernelProfiler::collect() {
  for (auto& [kernel, event] : pending_) {
    CL_CHECK(event.wait());
    cl_ulong start = 0, end = 0;
    CL_CHECK(event.getProfilingInfo(CL_PROFILING_COMMAND_START, &start));
    CL_CHECK(event.getProfilingInfo(CL_PROFILING_COMMAND_END, &end));
    Total& total = totals_[kernel];
    const double seconds = static_cast<double>(end - start) * 1e-9;
    ++total.launches;
    total.seconds += seconds;
    if (total.first_durations.size() < kMaxDurations) total.first_durations.push_back(seconds);
  }
  pending_.clear();
}

const std::map<std::string, KernelProfiler::Total>& KernelProfiler::totals() {
  collect();
  return totals_;
}

double KernelProfiler::total_seconds() {
  double sum = 0.0;
  for (const auto& [kernel, total] : totals()) sum += total.seconds;
  return sum;
}

void KernelProfiler::reset() {
  collect();
  totals_.clear();
}

}  // namespace radiosity
