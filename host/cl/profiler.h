// KernelProfiler: device time per kernel from profiling events, summed over launches.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cl/cl.h"

namespace radiosity {

class KernelProfiler {
 public:
  struct Total {
    long long launches = 0;
    double seconds = 0.0;
    std::vector<double> first_durations;  // seconds of the first kMaxDurations launches
  };
  static constexpr size_t kMaxDurations = 10000;

  // One command's times on the device's clock (ns), kept while tracing is on.
  struct Span {
    std::string command;
    cl_ulong queued = 0, submitted = 0, start = 0, end = 0;
  };

  // Keeps the event until collect(); collects by itself every few thousand launches.
  void record(const std::string& kernel, const cl::Event& event);
  // Keeps a command that is not a kernel (a read) for the trace only: not in the totals.
  void record_for_trace(const std::string& command, const cl::Event& event);
  // While on, collect() also keeps each command's span, in the order recorded.
  void set_tracing(bool on) { tracing_ = on; }
  std::vector<Span> take_trace();
  // Waits for the recorded events and adds their START..END spans to the totals.
  void collect();
  // Collected totals, by kernel name.
  const std::map<std::string, Total>& totals();
  double total_seconds();
  void reset();

 private:
  struct Pending {
    std::string command;
    cl::Event event;
    bool kernel;
  };
  std::vector<Pending> pending_;
  std::map<std::string, Total> totals_;
  bool tracing_ = false;
  std::vector<Span> trace_;
};

}  // namespace radiosity
