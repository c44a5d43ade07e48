// Helpers shared by the full-matrix sweeps: the gathered radiosity of one row, progress lines.
#pragma once

#include <cstdio>
#include <string>

#include "solve/cpu/methods.h"

namespace radiosity {

// sum_j K_ij B_j, in index order so every run adds in the same order.
inline glm::dvec3 gather(const FormFactorMatrix& matrix, size_t i,
                         const std::vector<glm::dvec3>& b) {
  const double* row = &matrix.values[i * matrix.n];
  glm::dvec3 sum(0.0);
  for (size_t j = 0; j < matrix.n; ++j) sum += row[j] * b[j];
  return sum;
}

inline void report_sweep(const SolveSettings& settings, const char* method,
                         const Solution& solution) {
  if (!settings.progress) return;
  char line[96];
  std::snprintf(line, sizeof line, "%s: sweep %d, residual %.3e", method, solution.iterations,
                solution.residual);
  settings.progress(line);
}

}  // namespace radiosity
