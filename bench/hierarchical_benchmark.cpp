// The hierarchical benchmark: hierarchical radiosity on the CPU reference and on an OpenCL
// device, converged, on the same scene and settings in one process, as a Markdown table.
//
// Each case (refinement settings that give a number of leaves) runs on the CPU (wall clock,
// median of --cpu-repeats) and on the device after a warm-up run that builds the programs
// (median of --repeats; device time from profiling events, and the wall clock of the whole
// solve including the host's round trips and the final download, with events and again
// without them). CPU/device compares wall clocks, the device's without events. The rows give the
// per-phase device times, the leaves and links of both, the host-device bytes per iteration and how
// far the device's leaf radiosity is from the CPU's.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_options.h"
#include "bench_output.h"
#include "cl/device.h"
#include "cl/kernel_source.h"
#include "cl/runtime.h"
#include "scene/scene_file.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "solve/solver.h"
#include "util/input_error.h"
#include "util/program_main.h"

namespace radiosity {
namespace {

using nlohmann::json;

const char* const kPhases[] = {"refine", "form_factors", "visibility", "gather", "push_pull"};

// Refinement settings of one row.
struct Case {
  std::string name;
  double eps = kDefaultRefineEpsilon;
  double min_area = kDefaultMinAreaFraction;
  int max_depth = kDefaultMaxDepth;
};

// "name:eps:min_area:max_depth;..." (min_area and max_depth may be left out).
std::vector<Case> parse_cases(const std::string& text) {
  std::vector<Case> cases;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ';');) {
    if (item.empty()) continue;
    std::stringstream fields(item);
    std::vector<std::string> parts;
    for (std::string part; std::getline(fields, part, ':');) parts.push_back(part);
    if (parts.size() < 2 || parts.size() > 4) {
      throw InputError("--cases", "'" + item + "' is not name:eps[:min_area[:max_depth]]");
    }
    Case c;
    c.name = parts[0];
    try {
      c.eps = std::stod(parts[1]);
      if (parts.size() > 2) c.min_area = std::stod(parts[2]);
      if (parts.size() > 3) c.max_depth = std::stoi(parts[3]);
    } catch (const std::logic_error&) {  // stod and stoi: not a number, or out of range
      throw InputError("--cases", "'" + item + "' has a field that is not a number");
    }
    if (!(c.eps > 0.0) || !(c.min_area >= 0.0) || c.max_depth < 0 || c.max_depth > kMaxDepthLimit) {
      throw InputError("--cases", "'" + item + "': eps must be positive, min_area not negative, " +
                                      "max_depth in 0.." + std::to_string(kMaxDepthLimit));
    }
    cases.push_back(c);
  }
  return cases;
}

// The scaling series: eps halving `steps` times from `first`, at a fine area limit and depth,
// so the leaves roughly double from one row to the next.
std::vector<Case> series_cases(double first, int steps) {
  std::vector<Case> cases;
  for (int i = 0; i < steps; ++i) {
    Case c;
    c.eps = first / std::pow(2.0, i);
    c.min_area = 1e-8;
    c.max_depth = 13;
    char name[32];
    std::snprintf(name, sizeof name, "series %d", i + 1);
    c.name = name;
    cases.push_back(c);
  }
  return cases;
}

struct Run {
  HierarchicalResult result;
  double wall_s = 0.0;                    // median of solve wall clock
  double device_s = 0.0;                  // OpenCL: median of device time
  double unprofiled_wall_s = 0.0;         // OpenCL: median wall clock with no profiling events
  std::map<std::string, double> phase_s;  // medians
  json kernels = json::object();          // OpenCL: launches and device seconds per solve
  json stage_s = json::object();          // OpenCL without events: setup, iterate (waiting), result
  json host_enqueue = json::object();     // OpenCL without events: host time in enqueue calls
  json trace = json::object();            // OpenCL: device commands and host calls of one solve
};

// The commands of one profiled solve on the device's clock, and the host's enqueue calls and
// waits in one solve without events (microseconds from the first of each), for --trace.
json device_trace(std::vector<KernelProfiler::Span> spans) {
  json commands = json::array();
  if (spans.empty()) return commands;
  std::sort(spans.begin(), spans.end(),
            [](const auto& a, const auto& b) { return a.start < b.start; });
  cl_ulong first = spans.front().queued;
  for (const auto& span : spans) first = std::min(first, span.queued);
  const auto us = [&](cl_ulong t) { return static_cast<double>(t - first) * 1e-3; };
  for (const auto& span : spans) {
    commands.push_back(
        {span.command, us(span.queued), us(span.submitted), us(span.start), us(span.end)});
  }
  return commands;
}

json host_trace(const std::vector<ClRuntime::HostSpan>& spans) {
  json calls = json::array();
  for (const auto& span : spans) calls.push_back({span.what, span.begin_s * 1e6, span.end_s * 1e6});
  return calls;
}

Run run_case(const Scene& scene, const SolveSettings& settings, ClRuntime* runtime, int repeats) {
  if (runtime) {
    solve_hierarchical(scene, settings, runtime);  // warm-up: program builds
    runtime->profiler().reset();
  }
  Run run;
  std::vector<double> walls, devices;
  std::map<std::string, std::vector<double>> phases;
  for (int i = 0; i < std::max(1, repeats); ++i) {
    if (runtime) runtime->profiler().set_tracing(i == 0);
    run.result = solve_hierarchical(scene, settings, runtime);
    if (runtime && i == 0) run.trace["device"] = device_trace(runtime->profiler().take_trace());
    const auto& t = run.result.solution.timings_s;
    walls.push_back(t.at("solve"));
    if (runtime) devices.push_back(t.at("device"));
    for (const char* phase : kPhases) phases[phase].push_back(t.at(phase));
  }
  run.wall_s = median(walls);
  run.device_s = median(devices);
  if (runtime) {
    const double solves = std::max(1, repeats);
    for (const auto& [name, total] : runtime->profiler().totals()) {
      // The first timed solve's launches one by one (microseconds), to tell rounds apart.
      const size_t first_solve = static_cast<size_t>(total.launches / std::max(1, repeats));
      std::vector<double> durations_us;
      for (size_t i = 0; i < std::min(first_solve, total.first_durations.size()); ++i) {
        durations_us.push_back(total.first_durations[i] * 1e6);
      }
      run.kernels[name] = {{"launches", total.launches / solves},
                           {"seconds", total.seconds / solves},
                           {"first_solve_us", durations_us}};
    }
    // Events cost the host time on some drivers: the same runs without them, wall clock only.
    runtime->set_profiling(false);
    runtime->reset_host_totals();
    std::vector<double> unprofiled;
    std::map<std::string, std::vector<double>> stages;
    for (int i = 0; i < std::max(1, repeats); ++i) {
      runtime->set_host_tracing(i == 0);
      const auto& t = solve_hierarchical(scene, settings, runtime).solution.timings_s;
      if (i == 0) run.trace["host"] = host_trace(runtime->take_host_trace());
      unprofiled.push_back(t.at("solve"));
      for (const char* stage : {"setup", "iterate", "waiting", "growing", "result"}) {
        stages[stage].push_back(t.at(stage));
      }
    }
    for (const auto& [what, total] : runtime->host_totals()) {
      run.host_enqueue[what] = {{"calls", double(total.calls) / solves},
                                {"seconds", total.seconds / solves}};
    }
    runtime->set_host_tracing(false);
    runtime->set_profiling(true);
    run.unprofiled_wall_s = median(unprofiled);
    for (auto& [stage, values] : stages) run.stage_s[stage] = median(values);
  }
  for (auto& [phase, values] : phases) run.phase_s[phase] = median(values);
  return run;
}

// How far the device's leaf radiosity is from the CPU's, over channels above 1e-3 of the
// largest: the worst and the median relative difference, and the fraction of leaves within 1e-4.
struct Agreement {
  bool same_leaves = false;
  double worst = 0.0, median = 0.0, within = 0.0;
};

Agreement compare(const HierarchicalResult& cpu, const HierarchicalResult& device) {
  Agreement a;
  const auto& expected = cpu.solution.radiosity;
  const auto& actual = device.solution.radiosity;
  a.same_leaves = expected.size() == actual.size();
  if (!a.same_leaves) return a;
  double largest = 0.0;
  for (const glm::dvec3& b : expected) largest = std::max({largest, b.x, b.y, b.z});
  std::vector<double> differences;
  size_t within = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    double leaf = 0.0;
    for (int c = 0; c < 3; ++c) {
      if (expected[i][c] <= 1e-3 * largest) continue;
      leaf = std::max(leaf, std::abs(actual[i][c] - expected[i][c]) / expected[i][c]);
    }
    differences.push_back(leaf);
    within += leaf <= 1e-4;
  }
  a.worst = differences.empty() ? 0.0 : *std::max_element(differences.begin(), differences.end());
  a.median = median(differences);
  a.within = expected.empty() ? 1.0 : double(within) / double(expected.size());
  return a;
}

// What one small launch and one blocking 4-byte read cost on this device, host wall clock: the
// floor under a solve that is a long chain of small steps. Launches of a 256-work-item copy,
// with profiling events and without, with 14 more buffer arguments (small or 8 MiB, held or
// written by the kernel), then reads, and what setting one buffer argument costs.
struct LaunchCost {
  double with_events_s = 0.0, without_events_s = 0.0, read_s = 0.0, pinned_read_s = 0.0,
         set_arg_s = 0.0, wide_s = 0.0, wide_reset_s = 0.0, wide_large_s = 0.0,
         wide_written_s = 0.0, wide_large_written_s = 0.0, allocate_s = 0.0, release_s = 0.0;
};

LaunchCost launch_cost(ClRuntime& runtime) {
  constexpr int kLaunches = 2000, kReads = 200;
  CopyProbe probe = copy_probe(runtime, 256, "launch probe");
  const cl::Buffer &from = probe.from, &to = probe.to;
  const cl::Program& program = probe.program;
  cl::Kernel& kernel = probe.kernel;
  // Both variants take the copy's two buffers, then b0 to b13, in the same places.
  using Beside = CopyFloat4BesideBuffers;
  using Into = CopyFloat4IntoBuffers;
  static_assert(int(Beside::from) == int(Into::from) && int(Beside::to) == int(Into::to) &&
                int(Beside::b0) == int(Into::b0) && Beside::b13 == Beside::b0 + 13 &&
                Into::b13 == Into::b0 + 13);
  // The copy with 14 more buffers of `bytes` each, held or written.
  const auto sixteen_buffers = [&](const char* name, size_t bytes, std::vector<cl::Buffer>& more) {
    cl::Kernel wide = make_kernel(program, name);
    CL_CHECK(wide.setArg(Beside::from, from));
    CL_CHECK(wide.setArg(Beside::to, to));
    for (cl_uint index = Beside::b0; index <= Beside::b13; ++index) {
      more.push_back(runtime.allocate(bytes, "launch probe"));
      CL_CHECK(wide.setArg(index, more.back()));
    }
    return wide;
  };
  constexpr size_t kSmall = 4096, kLarge = size_t(8) << 20;
  std::vector<cl::Buffer> untouched, large, written, large_written;
  cl::Kernel wide = sixteen_buffers(Beside::kName, kSmall, untouched);
  cl::Kernel wide_large = sixteen_buffers(Beside::kName, kLarge, large);
  cl::Kernel wide_written = sixteen_buffers(Into::kName, kSmall, written);
  cl::Kernel wide_large_written = sixteen_buffers(Into::kName, kLarge, large_written);
  // `before_each(i)` runs before launch i (setting arguments, or nothing).
  const auto per_launch = [&](cl::Kernel& kernel, bool events, const auto& before_each) {
    runtime.set_profiling(events);
    CL_CHECK(runtime.queue().finish());
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kLaunches; ++i) {
      before_each(i);
      runtime.launch(kernel, "launch probe", cl::NDRange(256), cl::NDRange(256));
    }
    CL_CHECK(runtime.queue().finish());
    runtime.profiler().collect();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    runtime.set_profiling(true);
    return seconds / kLaunches;
  };
  const auto nothing = [](int) {};
  // All 16 buffer arguments set again before each launch (the first two swapped).
  const auto set_all = [&](int i) {
    CL_CHECK(wide.setArg(Beside::from, i % 2 ? from : to));
    CL_CHECK(wide.setArg(Beside::to, i % 2 ? to : from));
    for (cl_uint index = Beside::b0; index <= Beside::b13; ++index) {
      CL_CHECK(wide.setArg(index, untouched[index - Beside::b0]));
    }
  };
  LaunchCost cost;
  per_launch(kernel, true, nothing);  // warm-up
  cost.with_events_s = per_launch(kernel, true, nothing);
  cost.without_events_s = per_launch(kernel, false, nothing);
  per_launch(wide, false, nothing);  // warm-up
  cost.wide_s = per_launch(wide, false, nothing);
  cost.wide_reset_s = per_launch(wide, false, set_all);
  for (cl::Kernel* k : {&wide_large, &wide_written, &wide_large_written}) {
    per_launch(*k, false, nothing);  // warm-up
  }
  cost.wide_large_s = per_launch(wide_large, false, nothing);
  cost.wide_written_s = per_launch(wide_written, false, nothing);
  cost.wide_large_written_s = per_launch(wide_large_written, false, nothing);
  // Reads into ordinary host memory, and into memory the driver allocated (and may pin).
  const auto launch_and_read = [&](float* value) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kReads; ++i) {
      runtime.launch(kernel, "launch probe", cl::NDRange(256), cl::NDRange(256));
      CL_CHECK(runtime.queue().enqueueReadBuffer(to, CL_TRUE, 0, sizeof *value, value));
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / kReads;
  };
  float value = 0.0f;
  cost.read_s = launch_and_read(&value);
  cl::Buffer host =
      runtime.allocate(sizeof(float), "launch probe", CL_MEM_ALLOC_HOST_PTR | CL_MEM_READ_WRITE);
  cl_int map_status = CL_SUCCESS;
  auto* pinned = static_cast<float*>(runtime.queue().enqueueMapBuffer(
      host, CL_TRUE, CL_MAP_READ | CL_MAP_WRITE, 0, sizeof(float), nullptr, nullptr, &map_status));
  CL_CHECK(map_status);
  cost.pinned_read_s = launch_and_read(pinned);
  CL_CHECK(runtime.queue().enqueueUnmapMemObject(host, pinned));
  CL_CHECK(runtime.queue().finish());
  constexpr int kSets = 20000;
  const auto set_start = std::chrono::steady_clock::now();
  for (int i = 0; i < kSets; ++i) CL_CHECK(kernel.setArg(CopyFloat4::to, i % 2 ? from : to));
  cost.set_arg_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - set_start).count() / kSets;
  // What growing one array costs the host: a 4 MiB buffer allocated and filled, then released.
  constexpr int kAllocations = 20;
  constexpr size_t kGrownBytes = size_t(4) << 20;
  std::vector<cl::Buffer> grown;
  const auto allocate_start = std::chrono::steady_clock::now();
  for (int i = 0; i < kAllocations; ++i) {
    grown.push_back(runtime.allocate(kGrownBytes, "growth probe"));
    CL_CHECK(runtime.queue().enqueueFillBuffer(grown.back(), cl_uint(0), 0, kGrownBytes));
  }
  CL_CHECK(runtime.queue().finish());
  cost.allocate_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - allocate_start).count() /
      kAllocations;
  const auto release_start = std::chrono::steady_clock::now();
  grown.clear();
  cost.release_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - release_start).count() /
      kAllocations;
  runtime.profiler().reset();
  return cost;
}

json phase_json(const Run& run) {
  json phases = json::object();
  for (const auto& [phase, seconds] : run.phase_s) phases[phase] = seconds;
  return phases;
}

int run(int argc, char** argv) {
  CLI::App app("hierarchical_benchmark: hierarchical radiosity, CPU reference vs OpenCL device");
  CpuDeviceOptions options(/*default_repeats=*/5, /*default_cpu_repeats=*/3);
  std::string trace_path, case_list = "1.7k:3.5e-3;75k:4.2e-5:1e-6;1M:3.3e-6:4e-8:12";
  double series_first = 0.0;
  int series_steps = 0, rays = kDefaultVisibilityRays;
  long long cpu_max_leaves = 2000000;
  size_t device_nodes = 0, device_links = 0;
  bool read_queue = false;
  int replacement_groups_per_unit = kDefaultReplacementGroupsPerUnit;
  add_cpu_device_options(app, options);
  app.add_option("--cases", case_list,
                 "name:eps[:min_area[:max_depth]];... (default: about 1,700, 75,000 and "
                 "1,000,000 leaves on the Cornell box)");
  app.add_option("--series", series_first, "also a scaling series: eps halving from this one");
  app.add_option("--series-steps", series_steps, "rows of the scaling series");
  app.add_option("--visibility-rays", rays, "rays per link (0: no occlusion)");
  app.add_option("--cpu-max-leaves", cpu_max_leaves,
                 "after a CPU run above this many leaves, later cases run on OpenCL only");
  app.add_option("--device-nodes", device_nodes,
                 "nodes the device arrays hold before they first grow (0: the solver's default)");
  app.add_option("--device-links", device_links,
                 "links the device arrays hold before they first grow (0: the solver's default)");
  app.add_flag("--read-queue", read_queue,
               "the rounds' reads of a copy of the counts on a queue of their own");
  app.add_option("--replacement-groups-per-unit", replacement_groups_per_unit,
                 "replacements per work-group grow from 16 while a round's groups still number "
                 "this many per compute unit (0: 16 always)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--trace", trace_path,
                 "write, per case, the device commands of one profiled solve (queued, submitted, "
                 "start, end) and the host's enqueue calls and waits of one solve without events, "
                 "as JSON (microseconds)");
  CLI11_PARSE(app, argc, argv);

  std::vector<Case> cases = parse_cases(case_list);
  if (series_steps > 0) {
    const std::vector<Case> series = series_cases(series_first, series_steps);
    cases.insert(cases.end(), series.begin(), series.end());
  }
  const Scene scene = load_scene(options.scene_path).scene;
  ClRuntime runtime(choose_device(options.device));
  const DeviceEntry& d = runtime.device();
  const std::string cpu = cpu_description(options.threads);
  const LaunchCost cost = launch_cost(runtime);
  std::printf(
      "OpenCL device: %s\nCPU: %s\nscene: %s, %d visibility rays\nsmall launch: %.1f us with "
      "events, %.1f us without (%.1f us with 16 buffer arguments, %.1f us setting them each time, "
      "%.1f us with 8 MiB buffers, %.1f us writing them, %.1f us writing 8 MiB ones); "
      "launch + blocking read: %.1f "
      "us (%.1f us into driver memory); setting a buffer argument: %.2f us\n\n",
      d.description().c_str(), cpu.c_str(), options.scene_path.c_str(), rays,
      cost.with_events_s * 1e6, cost.without_events_s * 1e6, cost.wide_s * 1e6,
      cost.wide_reset_s * 1e6, cost.wide_large_s * 1e6, cost.wide_written_s * 1e6,
      cost.wide_large_written_s * 1e6, cost.read_s * 1e6, cost.pinned_read_s * 1e6,
      cost.set_arg_s * 1e6);
  std::printf(
      "| case | eps | leaves | links (CPU) | iterations | CPU s | device wall s | without events s "
      "| device s | CPU/device | refine | form factors | visibility | gather | push/pull | "
      "bytes/iteration "
      "| result bytes | leaves within 1e-4 | worst rel. |\n");
  std::printf(
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
      "---:|---:|\n");

  json rows = json::array();
  json traces = json::object();
  bool cpu_allowed = true;
  for (const Case& c : cases) {
    SolveSettings settings;
    settings.method = Method::hierarchical;
    settings.visibility_rays = rays;
    settings.threads = options.threads;
    settings.hierarchical.eps = c.eps;
    settings.hierarchical.min_area = c.min_area;
    settings.hierarchical.max_depth = c.max_depth;
    settings.hierarchical.device_nodes = device_nodes;
    settings.hierarchical.device_links = device_links;
    settings.hierarchical.device_read_queue = read_queue;
    settings.hierarchical.device_replacement_groups_per_unit = replacement_groups_per_unit;
    settings.backend = Backend::opencl;
    const Run gpu = run_case(scene, settings, &runtime, options.repeats);
    traces[c.name] = gpu.trace;
    const IterationStats* heaviest = nullptr;
    for (const IterationStats& it : gpu.result.stats.iterations) {
      if (!heaviest || it.transfer_bytes > heaviest->transfer_bytes) heaviest = &it;
    }
    long long total_transfer = 0;
    for (const IterationStats& it : gpu.result.stats.iterations)
      total_transfer += it.transfer_bytes;
    const size_t iterations = gpu.result.stats.iterations.size();

    Run reference;
    bool has_cpu = false;
    if (cpu_allowed) {
      settings.backend = Backend::cpu;
      reference = run_case(scene, settings, nullptr, options.cpu_repeats);
      has_cpu = true;
      cpu_allowed = reference.result.stats.leaves <= cpu_max_leaves;
    }
    const Agreement agreement = has_cpu ? compare(reference.result, gpu.result) : Agreement{};
    const auto& g = gpu.phase_s;
    std::printf(
        "| %s | %.3g | %lld | %lld (%s) | %d | %s | %.4f | %.4f | %.4f | %s | %.4f | %.4f | %.4f | "
        "%.4f "
        "| %.4f | %.0f (max %lld) | %lld | %s | %s |\n",
        c.name.c_str(), c.eps, gpu.result.stats.leaves, gpu.result.solution.links,
        has_cpu ? std::to_string(reference.result.solution.links).c_str() : "-",
        gpu.result.solution.iterations,
        has_cpu ? std::to_string(reference.wall_s).substr(0, 7).c_str() : "-", gpu.wall_s,
        gpu.unprofiled_wall_s, gpu.device_s,
        has_cpu
            ? (std::to_string(reference.wall_s / gpu.unprofiled_wall_s).substr(0, 6) + "x").c_str()
            : "-",
        g.at("refine"), g.at("form_factors"), g.at("visibility"), g.at("gather"), g.at("push_pull"),
        iterations ? double(total_transfer) / iterations : 0.0,
        heaviest ? heaviest->transfer_bytes : 0, gpu.result.stats.result_bytes,
        has_cpu ? (std::to_string(100 * agreement.within).substr(0, 6) + "%").c_str() : "-",
        has_cpu ? std::to_string(agreement.worst).substr(0, 8).c_str() : "-");
    std::fflush(stdout);

    json row = {{"case", c.name},
                {"scene", options.scene_path},
                {"eps", c.eps},
                {"min_area", c.min_area},
                {"max_depth", c.max_depth},
                {"visibility_rays", rays},
                {"read_queue", read_queue},
                {"replacement_groups_per_unit", replacement_groups_per_unit},
                {"leaves", gpu.result.stats.leaves},
                {"nodes", gpu.result.stats.nodes},
                {"links", gpu.result.solution.links},
                {"iterations", gpu.result.solution.iterations},
                {"converged", gpu.result.solution.converged},
                {"device_wall_s", gpu.wall_s},
                {"device_wall_without_events_s", gpu.unprofiled_wall_s},
                {"device_stages_without_events_s", gpu.stage_s},
                {"device_s", gpu.device_s},
                {"device_phase_s", phase_json(gpu)},
                {"transfer_bytes_per_iteration", iterations ? total_transfer / iterations : 0},
                {"transfer_bytes_max_iteration", heaviest ? heaviest->transfer_bytes : 0},
                {"setup_bytes", gpu.result.stats.setup_bytes},
                {"result_bytes", gpu.result.stats.result_bytes},
                {"capacity_growths", gpu.result.stats.capacity_growths},
                {"device_kernels", gpu.kernels},
                {"host_enqueue_without_events", gpu.host_enqueue}};
    if (has_cpu) {
      row["cpu_leaves"] = reference.result.stats.leaves;
      row["cpu_links"] = reference.result.solution.links;
      row["cpu_wall_s"] = reference.wall_s;
      row["cpu_phase_s"] = phase_json(reference);
      row["cpu_over_device"] = reference.wall_s / gpu.unprofiled_wall_s;
      row["same_leaves"] = agreement.same_leaves;
      row["leaves_within_1e-4"] = agreement.within;
      row["median_relative_difference"] = agreement.median;
      row["worst_relative_difference"] = agreement.worst;
    }
    rows.push_back(row);
  }
  if (!trace_path.empty()) std::ofstream(trace_path) << traces.dump() << "\n";
  write_result(options.json_path, machine_record(d, cpu),
               {{"launch_s_with_events", cost.with_events_s},
                {"launch_s_without_events", cost.without_events_s},
                {"launch_s_16_buffer_arguments", cost.wide_s},
                {"launch_s_16_buffer_arguments_set_each", cost.wide_reset_s},
                {"launch_s_16_buffer_arguments_8mib", cost.wide_large_s},
                {"launch_s_16_buffer_arguments_written", cost.wide_written_s},
                {"launch_s_16_buffer_arguments_8mib_written", cost.wide_large_written_s},
                {"launch_and_read_s", cost.read_s},
                {"launch_and_read_mapped_s", cost.pinned_read_s},
                {"set_buffer_argument_s", cost.set_arg_s},
                {"allocate_and_fill_4mib_s", cost.allocate_s},
                {"release_4mib_s", cost.release_s},
                {"rows", rows}});
  return 0;
}

}  // namespace
}  // namespace radiosity

int main(int argc, char** argv) { return radiosity::run_main(radiosity::run, argc, argv); }
