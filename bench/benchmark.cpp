// The benchmark: CPU reference and OpenCL device on the same scenes in one process, as a table.
//
// For each element count (the max edge is searched to meet it), each method and each backend:
// a warm-up run that builds the programs, then repeated runs; the median is reported. Device
// times come from profiling events; CPU times from the wall clock.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench_options.h"
#include "bench_output.h"
#include "cl/device.h"
#include "cl/kernel_source.h"
#include "cl/runtime.h"
#include "mesh/mesh.h"
#include "scene/scene_file.h"
#include "solve/opencl/opencl_solver.h"
#include "solve/solver.h"
#include "util/input_error.h"
#include "util/program_main.h"

namespace radiosity {
namespace {

using nlohmann::json;

std::vector<int> parse_list(const std::string& text) {
  std::vector<int> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) values.push_back(std::stoi(item));
  return values;
}

// The max edge whose mesh comes closest to `target` elements (the count falls as the edge grows).
double max_edge_for(const Scene& scene, int target) {
  double low = default_max_edge(scene) * 1e-3, high = default_max_edge(scene) * 20.0;
  for (int step = 0; step < 60; ++step) {
    const double middle = std::sqrt(low * high);
    (build_mesh(scene, middle).elements.size() > static_cast<size_t>(target) ? low : high) = middle;
  }
  const size_t at_low = build_mesh(scene, low).elements.size();
  const size_t at_high = build_mesh(scene, high).elements.size();
  return std::abs(double(at_low) - target) < std::abs(double(at_high) - target) ? low : high;
}

// Bytes per second of a float4 copy of `bytes` (read plus written), median of 10 launches.
double copy_bandwidth(ClRuntime& runtime, size_t bytes) {
  const size_t count = bytes / sizeof(cl_float4);
  CopyProbe probe = copy_probe(runtime, count, "copy probe");
  runtime.profiler().reset();
  for (int run = 0; run < 11; ++run)
    runtime.launch(probe.kernel, "copy", cl::NDRange(count), cl::NDRange(256));
  std::vector<double> durations = runtime.profiler().totals().at("copy").first_durations;
  durations.erase(durations.begin());  // the first launch warms up
  runtime.profiler().reset();
  return 2.0 * count * sizeof(cl_float4) / median(durations);
}

struct Row {
  std::string method, backend, device;
  size_t elements = 0;
  int rays = 0;
  int iterations = 0;
  bool converged = false;
  double residual = 0.0, form_factor_s = 0.0, solve_s = 0.0, total_s = 0.0, wall_s = 0.0;
  double sweep_s = 0.0;  // mean Jacobi sweep of a run (OpenCL), median over runs
};

Row run_case(const Scene& scene, const Mesh& mesh, SolveSettings settings, ClRuntime* runtime,
             int repeats) {
  std::vector<double> ff, solve_times, total, wall, sweeps;
  Row row;
  for (int run = 0; run <= repeats; ++run) {
    if (runtime) runtime->profiler().reset();
    const auto start = std::chrono::steady_clock::now();
    const Solution solution = solve(scene, mesh, settings, runtime);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (run == 0 && runtime) continue;  // warm-up: program builds
    const double f =
        solution.timings_s.count("form_factors") ? solution.timings_s.at("form_factors") : 0.0;
    const double s = solution.timings_s.at("solve");
    ff.push_back(f);
    solve_times.push_back(s);
    total.push_back(runtime ? f + s : seconds);
    wall.push_back(seconds);
    if (runtime && settings.method == Method::jacobi) {
      // A sweep may take one launch per matrix band: its time is the launches' total per sweep.
      sweeps.push_back(runtime->profiler().totals().at("jacobi_sweep").seconds /
                       solution.iterations);
    }
    row.iterations = solution.iterations;
    row.converged = solution.converged;
    row.residual = solution.residual;
    if (!runtime && run + 1 >= repeats) break;
  }
  row.method = to_string(settings.method);
  row.backend = to_string(settings.backend);
  row.elements = mesh.elements.size();
  row.rays = settings.visibility_rays;
  row.form_factor_s = median(ff);
  row.solve_s = median(solve_times);
  row.total_s = median(total);
  row.wall_s = median(wall);
  row.sweep_s = median(sweeps);
  return row;
}

int run(int argc, char** argv) {
  CLI::App app("benchmark: CPU reference vs OpenCL device, full-matrix and progressive radiosity");
  CpuDeviceOptions options(/*default_repeats=*/3, /*default_cpu_repeats=*/1);
  std::string element_list = "150,1700,20000";
  std::string ray_list = "16", method_list = "jacobi,progressive";
  int cpu_max_elements = 25000, progressive_shot_cap = 5000;
  bool skip_cpu = false;
  add_cpu_device_options(app, options);
  app.add_option("--elements", element_list, "target element counts, comma-separated");
  app.add_option("--visibility-rays", ray_list, "visibility rays per pair, comma-separated");
  app.add_option("--methods", method_list, "jacobi and/or progressive");
  app.add_option("--cpu-max-elements", cpu_max_elements, "larger cases run on OpenCL only");
  app.add_option("--progressive-shot-cap", progressive_shot_cap,
                 "progressive refinement stops after this many shots if not converged");
  app.add_flag("--skip-cpu", skip_cpu, "OpenCL rows only");
  CLI11_PARSE(app, argc, argv);

  const Scene scene = load_scene(options.scene_path).scene;
  ClRuntime runtime(choose_device(options.device));
  const DeviceEntry& d = runtime.device();
  const double copy =
      copy_bandwidth(runtime, std::min<size_t>(d.max_allocation / 2, size_t(1) << 30));
  const std::string cpu = cpu_description(options.threads);
  std::printf("OpenCL device: %s\nCPU: %s\nscene: %s\ncopy bandwidth: %.1f GB/s\n\n",
              d.description().c_str(), cpu.c_str(), options.scene_path.c_str(), copy * 1e-9);
  std::printf(
      "| elements | rays | method | backend | form factors s | solve s | iterations | total s | "
      "CPU/this | pairs/s | sweep GB/s | sweep/copy |\n");
  std::printf("|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");

  json rows = json::array();
  for (const int target : parse_list(element_list)) {
    const Mesh mesh = build_mesh(scene, max_edge_for(scene, target));
    const size_t n = mesh.elements.size();
    for (const int rays : parse_list(ray_list)) {
      std::stringstream methods(method_list);
      for (std::string name; std::getline(methods, name, ',');) {
        SolveSettings settings;
        if (!parse_method(name, &settings.method)) throw InputError("--methods", "unknown " + name);
        settings.visibility_rays = rays;
        settings.threads = options.threads;
        if (settings.method == Method::progressive) {
          settings.max_iterations =
              static_cast<int>(std::min<long long>(100LL * n, progressive_shot_cap));
        }
        std::vector<Row> results;
        if (!skip_cpu && n <= static_cast<size_t>(cpu_max_elements)) {
          settings.backend = Backend::cpu;
          results.push_back(run_case(scene, mesh, settings, nullptr, options.cpu_repeats));
          results.back().device = cpu;
        }
        settings.backend = Backend::opencl;
        results.push_back(run_case(scene, mesh, settings, &runtime, options.repeats));
        results.back().device = d.name;
        const double cpu_total = results.size() > 1 ? results.front().total_s : 0.0;
        for (const Row& r : results) {
          const bool jacobi_device = r.backend == "opencl" && r.method == "jacobi";
          const double matrix_bytes = double(n) * padded_row_length(n) * sizeof(float);
          const double sweep_bandwidth =
              jacobi_device && r.sweep_s > 0 ? matrix_bytes / r.sweep_s : 0.0;
          const double pairs_per_s =
              r.method == "jacobi" && r.form_factor_s > 0 ? double(n) * n / r.form_factor_s : 0.0;
          std::printf(
              "| %zu | %d | %s | %s | %.4f | %.4f | %d%s | %.4f | %s | %.3g | %s | %s |\n", n, rays,
              r.method.c_str(), r.backend.c_str(), r.form_factor_s, r.solve_s, r.iterations,
              r.converged ? "" : " (cap)", r.total_s,
              cpu_total > 0 ? (std::to_string(cpu_total / r.total_s).substr(0, 6) + "x").c_str()
                            : "-",
              pairs_per_s,
              jacobi_device ? std::to_string(sweep_bandwidth * 1e-9).substr(0, 7).c_str() : "-",
              jacobi_device
                  ? (std::to_string(100 * sweep_bandwidth / copy).substr(0, 5) + "%").c_str()
                  : "-");
          std::fflush(stdout);
          rows.push_back({{"scene", options.scene_path},
                          {"elements", n},
                          {"visibility_rays", rays},
                          {"method", r.method},
                          {"backend", r.backend},
                          {"device", r.device},
                          {"form_factor_s", r.form_factor_s},
                          {"solve_s", r.solve_s},
                          {"iterations", r.iterations},
                          {"converged", r.converged},
                          {"residual", r.residual},
                          {"total_s", r.total_s},
                          {"wall_s", r.wall_s},
                          {"cpu_over_this", cpu_total > 0 ? cpu_total / r.total_s : 0.0},
                          {"pairs_per_s", pairs_per_s},
                          {"sweep_s", r.sweep_s},
                          {"sweep_bytes_per_s", sweep_bandwidth}});
        }
      }
    }
  }
  write_result(options.json_path, machine_record(d, cpu),
               {{"copy_bytes_per_s", copy}, {"rows", rows}});
  return 0;
}

}  // namespace
}  // namespace radiosity

int main(int argc, char** argv) { return radiosity::run_main(radiosity::run, argc, argv); }
