// Gauss-Seidel on the full matrix: each row uses the values already updated in this sweep.
#include "solve/cpu/methods.h"
#include "solve/cpu/sweep.h"

namespace radiosity {

Solution solve_gauss_seidel(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                            const SolveSettings& settings) {
  const size_t n = problem.size();
  const int max_sweeps = settings.max_iterations > 0 ? settings.max_iterations : kDefaultMaxSweeps;
  std::vector<glm::dvec3> b = problem.emission, change(n);
  Solution solution;
  while (solution.iterations < max_sweeps) {
    // Sequential by nature: row i reads rows < i of this sweep.
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec3 updated = problem.emission[i] + problem.reflectance[i] * gather(matrix, i, b);
      change[i] = updated - b[i];
      b[i] = updated;
    }
    ++solution.iterations;
    solution.residual = problem.relative_power(change);
    report_sweep(settings, "gauss-seidel", solution);
    if (solution.residual <= settings.tolerance) {
      solution.converged = true;
      break;
    }
  }
  solution.radiosity = std::move(b);
  return solution;
}

}  // namespace radiosity
