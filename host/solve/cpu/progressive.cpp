// Progressive refinement (shooting): the element of largest unshot power shoots to all others.
#include "solve/cpu/methods.h"
#include "solve/progress.h"
#include "util/memory_budget.h"
#include "util/parallel_for.h"

namespace radiosity {

namespace {

// Columns are cached only while the whole matrix would take at most this share of the memory
// available at the start; beyond that, each shot recomputes its column.
constexpr double kColumnCacheShare = 0.5;

template <typename Radiance>
size_t largest_unshot(const RadiosityProblem& problem, const std::vector<Radiance>& unshot) {
  size_t best = 0;
  double best_power = -1.0;
  for (size_t i = 0; i < unshot.size(); ++i) {
    const double power = problem.area[i] * power_sum(unshot[i]);
    if (power > best_power) {
      best_power = power;
      best = i;
    }
  }
  return best;
}

// Shooting with Radiance per element (solve/radiance.h): glm::dvec3, or double for a grey scene,
// whose three channels are the same numbers.
template <typename Radiance>
Solution shoot(const RadiosityProblem& problem, const SolveSettings& settings) {
  const size_t n = problem.size();
  const long long max_shots = settings.max_iterations > 0
                                  ? settings.max_iterations
                                  : static_cast<long long>(default_iteration_cap(
                                        kDefaultMaxShotsPerElement,
                                        max_reflectance(problem.reflectance), settings.tolerance)) *
                                        static_cast<long long>(n);
  const bool cache_columns = n * n * sizeof(double) <= kColumnCacheShare * available_memory_bytes();
  std::vector<std::vector<double>> cached(cache_columns ? n : 0);
  std::vector<double> scratch;

  const std::vector<Radiance> reflectance = as_radiance<Radiance>(problem.reflectance);
  std::vector<Radiance> b = as_radiance<Radiance>(problem.emission), unshot = b;
  Solution solution;
  std::vector<char> has_shot(n, 0);
  while (true) {
    solution.residual = problem.relative_power(unshot);
    if (solution.residual <= settings.tolerance) {
      solution.converged = true;
      break;
    }
    if (solution.iterations >= max_shots) break;
    const size_t shooter = largest_unshot(problem, unshot);
    std::vector<double>& column = cache_columns ? cached[shooter] : scratch;
    if (column.empty()) {
      column.resize(n);
      long long found = 0;
      // K_j,shooter: receiver j gathers from the shooter; the same entry as the matrix's (0
      // where unneeded effects are skipped and j reflects nothing: it would receive rho K = 0).
      parallel_for(n, settings.threads, 256, [&](size_t begin, size_t end) {
        for (size_t j = begin; j < end; ++j) {
          const bool needed = !settings.skip_unneeded_effects || problem.reflects(j);
          column[j] = needed ? problem.coupling(j, shooter) : 0.0;
        }
      });
      for (double k : column) found += k > 0.0;
      if (!has_shot[shooter]) solution.links += found;
    }
    has_shot[shooter] = 1;
    const Radiance shot = unshot[shooter];
    unshot[shooter] = Radiance(0.0);
    parallel_for(n, settings.threads, 1024, [&](size_t begin, size_t end) {
      for (size_t j = begin; j < end; ++j) {
        const Radiance received = reflectance[j] * column[j] * shot;
        b[j] += received;
        unshot[j] += received;
      }
    });
    if (!cache_columns) column.clear();
    ++solution.iterations;
    if (settings.on_iteration) settings.on_iteration(problem.mesh, as_colours(b));
    if (solution.iterations % 64 == 0) {
      report_progress(settings, "progressive", "shot", solution.iterations, "unshot",
                      solution.residual);
    }
  }
  solution.radiosity = as_colours(b);
  return solution;
}

}  // namespace

Solution solve_progressive(const RadiosityProblem& problem, const SolveSettings& settings) {
  if (settings.skip_unneeded_effects && problem.grey()) return shoot<double>(problem, settings);
  return shoot<glm::dvec3>(problem, settings);
}

}  // namespace radiosity
