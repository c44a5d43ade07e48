// The command-line options of the CPU-vs-device benchmarks that mean the same in each of them.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace radiosity {

// The scene, the device, the timed runs of each backend, the CPU's threads and the result file.
// The repeat counts default to each benchmark's own.
struct CpuDeviceOptions {
  CpuDeviceOptions(int default_repeats, int default_cpu_repeats)
      : repeats(default_repeats), cpu_repeats(default_cpu_repeats) {}

  std::string scene_path = "scenes/cornell-box.json";
  std::string device;
  int repeats;
  int cpu_repeats;
  int threads = 0;
  std::string json_path;
};

inline void add_cpu_device_options(CLI::App& app, CpuDeviceOptions& options) {
  app.add_option("--scene", options.scene_path, "scene file (default scenes/cornell-box.json)");
  app.add_option("--device", options.device, "OpenCL device (index or name part)");
  app.add_option("--repeats", options.repeats, "timed OpenCL runs after the warm-up (median)");
  app.add_option("--cpu-repeats", options.cpu_repeats, "timed CPU runs (median)");
  app.add_option("--threads", options.threads, "CPU threads (default: all)");
  app.add_option("--json", options.json_path, "write the rows as JSON");
}

}  // namespace radiosity
