// What skipping the effects a scene does not call for saves: each scene and CPU method solved
// with SolveSettings::skip_unneeded_effects on and off, the median wall time of each, the
// largest difference of B between them and the effects the skipping solve reported.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "scene/scene_file.h"
#include "solve/solver.h"
#include "util/clock.h"
#include "util/input_error.h"
#include "util/program_main.h"

namespace radiosity {
namespace {

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t m = values.size() / 2;
  return values.size() % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
}

struct Run {
  double seconds = 0.0;
  size_t elements = 0;
  Solution solution;
};

Run solve_once(const Scene& scene, double max_edge, const SolveSettings& settings) {
  Run run;
  const auto start = Clock::now();
  if (settings.method == Method::hierarchical) {
    HierarchicalResult result = solve_hierarchical(scene, settings);
    run.elements = result.leaves.elements.size();
    run.solution = std::move(result.solution);
  } else {
    const Mesh mesh = build_mesh(scene, max_edge);
    run.elements = mesh.elements.size();
    run.solution = solve(scene, mesh, settings);
  }
  run.seconds = seconds_since(start);
  return run;
}

// The largest |B_a - B_b| over the largest B, any element and channel; 1 where the element
// counts differ (a hierarchy refined otherwise).
double relative_difference(const Solution& a, const Solution& b) {
  if (a.radiosity.size() != b.radiosity.size()) return 1.0;
  double largest = 0.0, difference = 0.0;
  for (size_t i = 0; i < a.radiosity.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      largest = std::max(largest, std::abs(b.radiosity[i][c]));
      difference = std::max(difference, std::abs(a.radiosity[i][c] - b.radiosity[i][c]));
    }
  }
  return largest > 0.0 ? difference / largest : difference;
}

std::string effects_of(const Solution& solution) {
  std::string names;
  for (const SkippedEffect& s : solution.skipped) names += (names.empty() ? "" : ", ") + s.effect;
  return names.empty() ? "none" : names;
}

int run(int argc, char** argv) {
  CLI::App app(
      "skip_benchmark: each scene solved on the CPU with and without the skips of the "
      "effects it does not call for");
  std::vector<std::string> scenes;
  std::string method_list = "jacobi,progressive,hierarchical";
  int repeats = 3, threads = 0;
  app.add_option("scenes", scenes, "scene files (.json or .obj)")->required();
  app.add_option("--methods", method_list, "CPU methods, comma-separated");
  app.add_option("--repeats", repeats, "timed runs of each (median)")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "CPU threads (default: all)");
  CLI11_PARSE(app, argc, argv);

  std::printf("| scene | method | elements | full s | skipping s | saved | max dB/B | skipped |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---|\n");
  for (const std::string& path : scenes) {
    const Scene scene = load_scene(path).scene;
    const double max_edge = default_max_edge(scene);
    std::stringstream methods(method_list);
    for (std::string name; std::getline(methods, name, ',');) {
      SolveSettings settings;
      if (!parse_method(name, &settings.method)) throw InputError("--methods", "unknown " + name);
      settings.threads = threads;
      std::vector<double> seconds[2];
      Run last[2];
      // In turns, so that a change of the machine's load falls on both alike.
      for (int r = 0; r < repeats; ++r) {
        for (const bool skip : {false, true}) {
          settings.skip_unneeded_effects = skip;
          last[skip] = solve_once(scene, max_edge, settings);
          seconds[skip].push_back(last[skip].seconds);
        }
      }
      const double full = median(seconds[0]), skipping = median(seconds[1]);
      std::printf("| %s | %s | %zu | %.3f | %.3f | %.0f%% | %.1e | %s |\n", path.c_str(),
                  name.c_str(), last[1].elements, full, skipping, 100.0 * (1.0 - skipping / full),
                  relative_difference(last[1].solution, last[0].solution),
                  effects_of(last[1].solution).c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace radiosity

int main(int argc, char** argv) { return radiosity::run_main(radiosity::run, argc, argv); }
