// Helpers shared by the full-matrix sweeps: the gathered radiosity of one row, the sweep loop.
#pragma once

#include "solve/cpu/methods.h"
#include "solve/progress.h"

namespace radiosity {

// sum_j K_ij B_j, in index order so every run adds in the same order.
inline glm::dvec3 gather(const FormFactorMatrix& matrix, size_t i,
                         const std::vector<glm::dvec3>& b) {
  const double* row = &matrix.values[i * matrix.n];
  glm::dvec3 sum(0.0);
  for (size_t j = 0; j < matrix.n; ++j) sum += row[j] * b[j];
  return sum;
}

// Runs sweep(b, change) until the area-weighted change falls below the tolerance or the cap
// is reached; `change` receives B_new - B_old of each element.
template <typename Sweep>
Solution iterate_sweeps(const RadiosityProblem& problem, const SolveSettings& settings,
                        const char* method, Sweep sweep) {
  const int max_sweeps = settings.max_iterations > 0 ? settings.max_iterations : kDefaultMaxSweeps;
  std::vector<glm::dvec3> b = problem.emission, change(problem.size());
  Solution solution;
  while (solution.iterations < max_sweeps) {
    sweep(b, change);
    ++solution.iterations;
    solution.residual = problem.relative_power(change);
    report_progress(settings, method, "sweep", solution.iterations, "residual", solution.residual);
    if (solution.residual <= settings.tolerance) {
      solution.converged = true;
      break;
    }
  }
  solution.radiosity = std::move(b);
  return solution;
}

}  // namespace radiosity
