// What the benchmarks share: the record of the machine they ran on, how they write their JSON,
// the median they report, and the copy kernel the device benchmarks probe the device with.
#pragma once

#include <algorithm>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cl/device.h"
#include "cl/kernel_source.h"
#include "cl/runtime.h"
#include "solve/opencl/kernel_signatures.h"
#include "solve/cpu/cpu_info.h"
#include "util/parallel_for.h"

namespace radiosity {

inline double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t m = values.size() / 2;
  return values.size() % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
}

// kernels/copy.cl built, and its float4 copy bound from a buffer of `count` float4s (filled
// with ones) to another: what the device benchmarks time for bandwidth and launch cost. Its
// kernels are plain cl::Kernels, their arguments set at the indices of their signatures
// (kernel_signatures.h): the launch-cost probe times the driver's own argument setting, which a
// BoundKernel skips for an argument that did not change.
struct CopyProbe {
  cl::Program program;  // copy.cl: also the copy's variants beside more buffer arguments
  cl::Buffer from, to;
  cl::Kernel kernel;  // copy_float4(from, to)
};

inline CopyProbe copy_probe(ClRuntime& runtime, size_t count, const std::string& what) {
  CopyProbe probe;
  const size_t bytes = count * sizeof(cl_float4);
  probe.from = runtime.allocate(bytes, what);
  probe.to = runtime.allocate(bytes, what);
  CL_CHECK(runtime.queue().enqueueFillBuffer(probe.from, cl_float(1.0f), 0, bytes));
  probe.program = runtime.build("copy", program_source("copy.cl"), "-cl-std=CL1.2");
  probe.kernel = make_kernel(probe.program, CopyFloat4::kName);
  CL_CHECK(probe.kernel.setArg(CopyFloat4::from, probe.from));
  CL_CHECK(probe.kernel.setArg(CopyFloat4::to, probe.to));
  return probe;
}

// "CPU model (N threads)" for `threads` (0: every hardware thread).
inline std::string cpu_description(int threads) {
  return cpu_model_name() + " (" + std::to_string(thread_count(threads)) + " threads)";
}

// The date (UTC), the OpenCL device and the CPU, which every result file starts from.
inline nlohmann::json machine_record(const DeviceEntry& device, const std::string& cpu) {
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  return {{"date", date}, {"opencl_device", device.description()}, {"cpu", cpu}};
}

inline void write_json(const std::string& path, const nlohmann::json& result) {
  std::ofstream(path) << result.dump(2) << "\n";
}

// A benchmark's result file: its machine record with its own fields added. An empty path (no
// --json given) writes nothing.
inline void write_result(const std::string& path, nlohmann::json record,
                         const nlohmann::json& fields) {
  if (path.empty()) return;
  record.update(fields);
  write_json(path, record);
}

}  // namespace radiosity
