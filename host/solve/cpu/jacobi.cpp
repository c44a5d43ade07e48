// Jacobi iteration on the full matrix: B <- E + rho K B, rows in parallel.
#include "solve/cpu/methods.h"
#include "solve/cpu/sweep.h"
#include "util/parallel_for.h"

namespace radiosity {

Solution solve_jacobi(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                      const SolveSettings& settings) {
  std::vector<glm::dvec3> next(problem.size());
  return iterate_sweeps(
      problem, matrix, settings, "jacobi",
      [&](std::vector<glm::dvec3>& b, std::vector<glm::dvec3>& change) {
        parallel_for(b.size(), settings.threads, 64, [&](size_t begin, size_t end) {
          for (size_t i = begin; i < end; ++i) {
            next[i] = problem.emission[i] + problem.reflectance[i] * gather(matrix, i, b);
            change[i] = next[i] - b[i];
          }
        });
        b.swap(next);
      });
}

}  // namespace radiosity
