// The full form-factor matrix on the CPU: every unordered element pair once, rows in parallel.
#include <atomic>
#include <utility>

#include "solve/cpu/methods.h"
#include "util/memory_budget.h"
#include "util/parallel_for.h"

namespace radiosity {

FormFactorMatrix build_formfactor_matrix(const RadiosityProblem& problem,
                                         const SolveSettings& settings) {
  const size_t n = problem.size();
  require_memory(n * n * sizeof(double),
                 "the form-factor matrix of " + std::to_string(n) + " elements",
                 "use --method progressive, which needs no matrix, or a larger --max-edge");
  FormFactorMatrix matrix;
  matrix.n = n;
  matrix.values.assign(n * n, 0.0);
  std::atomic<long long> nonzero{0};
  std::atomic<size_t> rows_done{0};
  // Row a owns the pairs (a, b > a) and writes both K_ab and K_ba: no entry is written twice.
  // The row of an element that reflects nothing stays 0 where unneeded effects are skipped.
  const auto row_needed = [&](size_t i) {
    return !settings.skip_unneeded_effects || problem.reflects(i);
  };
  parallel_for(n, settings.threads, 4, [&](size_t begin, size_t end) {
    long long found = 0;
    for (size_t a = begin; a < end; ++a) {
      const bool row_a = row_needed(a);
      for (size_t b = a + 1; b < n; ++b) {
        const bool row_b = row_needed(b);
        if (!row_a && !row_b) continue;
        const auto [k_ab, k_ba] = row_a && row_b ? problem.coupling_pair(a, b)
                                  : row_a        ? std::pair(problem.coupling(a, b), 0.0)
                                                 : std::pair(0.0, problem.coupling(b, a));
        matrix.values[a * n + b] = k_ab;
        matrix.values[b * n + a] = k_ba;
        found += (k_ab > 0.0) + (k_ba > 0.0);
      }
    }
    nonzero += found;
    const size_t done = rows_done += end - begin;
    if (settings.progress) {
      settings.progress("form factors: row " + std::to_string(done) + " of " + std::to_string(n));
    }
  });
  matrix.nonzero = nonzero;
  return matrix;
}

}  // namespace radiosity
