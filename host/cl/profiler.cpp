// KernelProfiler: device time per kernel from profiling events, summed over launches.
#include "cl/profiler.h"

#include <utility>

namespace radiosity {

namespace {
// Bounds the memory held by events of long runs (progressive refinement launches per shot).
constexpr size_t kMaxPendingEvents = 4096;
}  // namespace

void KernelProfiler::record(const std::string& kernel, const cl::Event& event) {
  pending_.push_back({kernel, event, true});
  if (pending_.size() >= kMaxPendingEvents) collect();
}

void KernelProfiler::record_for_trace(const std::string& command, const cl::Event& event) {
  if (!tracing_) return;
  pending_.push_back({command, event, false});
  if (pending_.size() >= kMaxPendingEvents) collect();
}

void KernelProfiler::collect() {
  for (Pending& p : pending_) {
    CL_CHECK(p.event.wait());
    Span span{p.command};
    CL_CHECK(p.event.getProfilingInfo(CL_PROFILING_COMMAND_START, &span.start));
    CL_CHECK(p.event.getProfilingInfo(CL_PROFILING_COMMAND_END, &span.end));
    if (tracing_) {
      CL_CHECK(p.event.getProfilingInfo(CL_PROFILING_COMMAND_QUEUED, &span.queued));
      CL_CHECK(p.event.getProfilingInfo(CL_PROFILING_COMMAND_SUBMIT, &span.submitted));
      trace_.push_back(span);
    }
    if (!p.kernel) continue;
    Total& total = totals_[p.command];
    const double seconds = static_cast<double>(span.end - span.start) * 1e-9;
    ++total.launches;
    total.seconds += seconds;
    if (total.first_durations.size() < kMaxDurations) total.first_durations.push_back(seconds);
  }
  pending_.clear();
}

std::vector<KernelProfiler::Span> KernelProfiler::take_trace() {
  collect();
  return std::exchange(trace_, {});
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
  trace_.clear();
}

}  // namespace radiosity
