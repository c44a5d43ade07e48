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

  // Keeps the event until collect(); collects by itself every few thousand launches.
  void record(const std::string& kernel, const cl::Event& event);
  // Waits for the recorded events and adds their START..END spans to the totals.
  void collect();
  // Collected totals, by kernel name.
  const std::map<std::string, Total>& totals();
  double total_seconds();
  void reset();

 private:
  std::vector<std::pair<std::string, cl::Event>> pending_;
  std::map<std::string, Total> totals_;
};

}  // namespace radiosity
