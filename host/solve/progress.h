// Progress lines of the iterative solvers ("jacobi: sweep 12, residual 3.1e-04").
#pragma once

#include <cstdio>

#include "solve/settings.h"

namespace radiosity {

inline void report_progress(const SolveSettings& settings, const char* method, const char* step,
                            long long count, const char* measure, double value) {
  if (settings.progress_step) settings.progress_step(count, value);
  if (!settings.progress) return;
  char line[128];
  std::snprintf(line, sizeof line, "%s: %s %lld, %s %.3e", method, step, count, measure, value);
  settings.progress(line);
}

}  // namespace radiosity
