// The direct dense solve: (I - rho K) B = E by LU with partial pivoting, one system per channel.
#include <algorithm>
#include <cmath>
#include <utility>

#include "solve/cpu/methods.h"
#include "solve/cpu/sweep.h"
#include "util/input_error.h"
#include "util/parallel_for.h"

namespace radiosity {

namespace {

// A pivot below this fraction of its row's largest entry (before elimination) makes the
// system numerically singular: its solution would be rounding error amplified past 1e12.
constexpr double kSingularPivot = 1e-12;

// Solves a x = rhs in place (a: n x n row-major, destroyed) with partial pivoting. Throws
// InputError when the system is numerically singular.
void lu_solve(std::vector<double>& a, std::vector<double>& rhs, size_t n, int threads) {
  std::vector<double> row_scale(n, 0.0);
  for (size_t r = 0; r < n; ++r) {
    for (size_t c = 0; c < n; ++c) row_scale[r] = std::max(row_scale[r], std::abs(a[r * n + c]));
  }
  for (size_t k = 0; k < n; ++k) {
    size_t pivot = k;
    for (size_t r = k + 1; r < n; ++r) {
      if (std::abs(a[r * n + k]) > std::abs(a[pivot * n + k])) pivot = r;
    }
    if (std::abs(a[pivot * n + k]) <= kSingularPivot * row_scale[pivot]) {
      throw InputError("--method direct",
                       "no finite solution: the radiosity system is numerically singular "
                       "(reflectance 1 where no light leaves?); make a reflectance less than 1 "
                       "or open the scene");
    }
    if (pivot != k) {
      for (size_t c = 0; c < n; ++c) std::swap(a[k * n + c], a[pivot * n + c]);
      std::swap(rhs[k], rhs[pivot]);
      std::swap(row_scale[k], row_scale[pivot]);
    }
    const double* pivot_row = &a[k * n];
    parallel_for(n - k - 1, threads, 16, [&](size_t begin, size_t end) {
      for (size_t r = k + 1 + begin; r < k + 1 + end; ++r) {
        double* row = &a[r * n];
        const double factor = row[k] / pivot_row[k];
        if (factor == 0.0) continue;
        for (size_t c = k; c < n; ++c) row[c] -= factor * pivot_row[c];
        rhs[r] -= factor * rhs[k];
      }
    });
  }
  for (size_t k = n; k-- > 0;) {
    double sum = rhs[k];
    for (size_t c = k + 1; c < n; ++c) sum -= a[k * n + c] * rhs[c];
    rhs[k] = sum / a[k * n + k];
  }
}

}  // namespace

Solution solve_direct(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                      const SolveSettings& settings) {
  const size_t n = problem.size();
  Solution solution;
  solution.radiosity.assign(n, glm::dvec3(0.0));
  for (int channel = 0; channel < 3; ++channel) {
    std::vector<double> system(n * n), rhs(n);
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) {
        system[i * n + j] =
            (i == j ? 1.0 : 0.0) - problem.reflectance[i][channel] * matrix.at(i, j);
      }
      rhs[i] = problem.emission[i][channel];
    }
    lu_solve(system, rhs, n, settings.threads);
    for (size_t i = 0; i < n; ++i) solution.radiosity[i][channel] = rhs[i];
  }
  // The residual of the computed solution, in the same measure as the iterative methods.
  std::vector<glm::dvec3> residual(n);
  for (size_t i = 0; i < n; ++i) {
    residual[i] = problem.emission[i] +
                  problem.reflectance[i] * gather(matrix, i, solution.radiosity) -
                  solution.radiosity[i];
  }
  solution.residual = problem.relative_power(residual);
  solution.iterations = 1;
  solution.converged = true;
  return solution;
}

}  // namespace radiosity
