// ClRuntime: one device's context and profiling queue, program builds (cached), kernel launches.
#pragma once

#include <chrono>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "cl/cl.h"
#include "cl/device.h"
#include "cl/profiler.h"

namespace radiosity {

// Where compiled program binaries are kept between runs; unset or empty: no cache.
constexpr const char* kProgramCacheVariable = "RADIOSITY_KERNEL_CACHE";
// TOTAL[,BUFFER] in bytes: lowers the device memory and the largest buffer the allocator sees,
// to exercise the out-of-memory and several-buffer paths on any machine.
constexpr const char* kDeviceMemoryLimitVariable = "RADIOSITY_DEVICE_MEMORY_LIMIT";

class ClRuntime {
 public:
  explicit ClRuntime(const DeviceEntry& device);

  const DeviceEntry& device() const { return device_; }
  const cl::Context& context() const { return context_; }
  // The queue in use: with profiling enabled while profiling() is on, else one without.
  cl::CommandQueue& queue() { return profiling_ ? queue_ : plain_queue_; }
  // A queue for small reads that the work queue must not wait behind (with profiling, for the
  // trace): on some drivers the command after a read starts well after it ends, while one
  // kernel follows another closely (docs/RESULTS.md). Its commands wait for the events they
  // are given.
  cl::CommandQueue& read_queue() { return read_queue_; }
  KernelProfiler& profiler() { return profiler_; }

  // The host time of program builds (from source or from the cache) counts under this name.
  static constexpr const char* kBuildPrograms = "build programs";
  // Builds `source` for this device; a failed build throws with the options and the build log.
  // A program built before in this runtime is returned as it is; with RADIOSITY_KERNEL_CACHE
  // set, binaries on disk are reused when source, options, device and driver are the same.
  cl::Program build(const std::string& name, const std::string& source, const std::string& options);

  // Enqueues `kernel` and records its event under `name` for the profile (unless profiling is
  // off: then no event is made, on a queue without profiling, which is cheaper on some
  // drivers).
  void launch(const cl::Kernel& kernel, const std::string& name, const cl::NDRange& global,
              const cl::NDRange& local = cl::NullRange);
  // The same, always with an event (for a command of another queue to wait for), returned.
  cl::Event launch_with_event(const cl::Kernel& kernel, const std::string& name,
                              const cl::NDRange& global, const cl::NDRange& local = cl::NullRange);
  bool profiling() const { return profiling_; }

  // Host time spent in enqueue calls and waits, by what was enqueued or waited for: kernel
  // launches without profiling, and what callers add. Where the host, not the device, bounds a
  // chain of small launches, this is where its time goes.
  using HostClock = std::chrono::steady_clock;
  struct HostTotal {
    long long calls = 0;
    double seconds = 0.0;
  };
  // One call's span, kept while host tracing is on: seconds since the tracing began.
  struct HostSpan {
    std::string what;
    double begin_s = 0.0, end_s = 0.0;
  };
  void add_host_time(const std::string& what, HostClock::time_point begin,
                     HostClock::time_point end);
  const std::map<std::string, HostTotal>& host_totals() const { return host_totals_; }
  void reset_host_totals() { host_totals_.clear(); }
  void set_host_tracing(bool on);
  std::vector<HostSpan> take_host_trace() { return std::exchange(host_trace_, {}); }
  // Switches between the two queues, after the one in use has finished its work.
  void set_profiling(bool on);

  // A device buffer of `bytes`; throws InputError naming what it is for, the bytes needed and
  // the device's limits when it cannot fit.
  cl::Buffer allocate(size_t bytes, const std::string& what,
                      cl_mem_flags flags = CL_MEM_READ_WRITE);

 private:
  cl::Program build_uncached(const std::string& name, const std::string& source,
                             const std::string& options);

  DeviceEntry device_;
  cl::Context context_;
  cl::CommandQueue queue_, plain_queue_, read_queue_;
  KernelProfiler profiler_;
  bool profiling_ = true;
  std::map<std::string, cl::Program> built_;  // by source and options
  std::map<std::string, HostTotal> host_totals_;
  bool host_tracing_ = false;
  HostClock::time_point host_trace_start_;
  std::vector<HostSpan> host_trace_;
};

}  // namespace radiosity
