// Jacobi iteration on the full matrix: B <- E + rho K B, rows in parallel.
#include "solve/cpu/methods.h"
#include "solve/cpu/parallel_for.h"
#include "solve/cpu/sweep.h"

namespace radiosity {

Solution solve_jacobi(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                      const SolveSettings& settings) {
  const size_t n = problem.size();
  const int max_sweeps = settings.max_iterations > 0 ? settings.max_iterations : kDefaultMaxSweeps;
  std::vector<glm::dvec3> b = problem.emission, next(n), change(n);
  Solution solution;
  while (solution.iterations < max_sweeps) {
    parallel_for(n, settings.threads, 64, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) {
        next[i] = problem.emission[i] + problem.reflectance[i] * gather(matrix, i, b);
        change[i] = next[i] - b[i];
      }
    });
    b.swap(next);
    ++solution.iterations;
    solution.residual = problem.relative_power(change);
    report_sweep(settings, "jacobi", solution);
    if (solution.residual <= settings.tolerance) {
      solution.converged = true;
      break;
    }
  }
  solution.radiosity = std::move(b);
  return solution;
}

}  // namespace radiosity
