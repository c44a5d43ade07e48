// Helpers shared by the full-matrix sweeps: the gathered radiosity of one row, the sweep loop.
#pragma once

#include "shared/ambient_correction.h"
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

// rho_i kappa_i of every element, kappa_i = sum_j K_ij: what it gains per unit of constant
// radiosity (ambient_correction.h).
inline std::vector<glm::dvec3> ambient_gains(const RadiosityProblem& problem,
                                             const FormFactorMatrix& matrix) {
  std::vector<glm::dvec3> gains(matrix.n);
  for (size_t i = 0; i < matrix.n; ++i) {
    const double* row = &matrix.values[i * matrix.n];
    double kappa = 0.0;
    for (size_t j = 0; j < matrix.n; ++j) kappa += row[j];
    gains[i] = problem.reflectance[i] * kappa;
  }
  return gains;
}

// Runs sweep(b, change) until the area-weighted change falls below the tolerance or the cap
// is reached; `change` receives B_new - B_old of each element. After each sweep the ambient
// step (ambient_correction.h) is added to every element, down to no less than 0.
template <typename Sweep>
Solution iterate_sweeps(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                        const SolveSettings& settings, const char* method, Sweep sweep) {
  const int max_sweeps =
      iteration_cap(settings, kDefaultMaxSweeps, max_reflectance(problem.reflectance));
  std::vector<glm::dvec3> b = problem.emission, change(problem.size());
  const std::vector<glm::dvec3> gains = ambient_gains(problem, matrix);
  glm::dvec3 escape(0.0);
  double area = 0.0;
  for (size_t i = 0; i < b.size(); ++i) {
    escape += problem.area[i] * (1.0 - gains[i]);
    area += problem.area[i];
  }
  Solution solution;
  while (solution.iterations < max_sweeps) {
    sweep(b, change);
    ++solution.iterations;
    solution.residual = problem.relative_power(change);
    glm::dvec3 step_power(0.0);
    for (size_t i = 0; i < b.size(); ++i) step_power += problem.area[i] * change[i];
    glm::dvec3 scale;
    for (int c = 0; c < 3; ++c) scale[c] = ambient_scale(step_power[c], escape[c], area);
    for (size_t i = 0; i < b.size(); ++i) {
      for (int c = 0; c < 3; ++c) b[i][c] = ambient_step_of(b[i][c], scale[c], gains[i][c]);
    }
    report_progress(settings, method, "sweep", solution.iterations, "residual", solution.residual);
    if (settings.on_iteration) settings.on_iteration(problem.mesh, b);
    if (solution.residual <= settings.tolerance) {
      solution.converged = true;
      break;
    }
  }
  solution.radiosity = std::move(b);
  return solution;
}

}  // namespace radiosity
