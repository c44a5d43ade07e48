// Gauss-Seidel on the full matrix: each row uses the values already updated in this sweep.
#include "solve/cpu/methods.h"
#include "solve/cpu/sweep.h"

namespace radiosity {

Solution solve_gauss_seidel(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                            const SolveSettings& settings) {
  return iterate_sweeps(problem, matrix, settings, "gauss-seidel",
                        [&](std::vector<glm::dvec3>& b, std::vector<glm::dvec3>& change) {
                          // Sequential by nature: row i reads rows < i of this sweep.
                          for (size_t i = 0; i < b.size(); ++i) {
                            const glm::dvec3 updated =
                                problem.emission[i] + problem.reflectance[i] * gather(matrix, i, b);
                            change[i] = updated - b[i];
                            b[i] = updated;
                          }
                        });
}

}  // namespace radiosity
