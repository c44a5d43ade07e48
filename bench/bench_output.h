// What both device benchmarks record of the machine they ran on, and how they write their JSON.
#pragma once

#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cl/device.h"
#include "solve/cpu/cpu_info.h"
#include "util/parallel_for.h"

namespace radiosity {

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

}  // namespace radiosity
