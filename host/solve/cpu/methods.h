// The CPU solvers (double precision): full matrix (Jacobi, Gauss-Seidel, direct) and shooting.
#pragma once

#include <vector>

#include "solve/problem.h"
#include "solve/settings.h"
#include "solve/solution.h"

namespace radiosity {

// The gather matrix K_ij = F_ij V_ij (row: receiver), n x n, row-major.
struct FormFactorMatrix {
  size_t n = 0;
  std::vector<double> values;
  long long nonzero = 0;
  double at(size_t receiver, size_t sender) const { return values[receiver * n + sender]; }
};

// Each unordered pair once (one visibility test for both directions), rows in parallel.
FormFactorMatrix build_formfactor_matrix(const RadiosityProblem& problem,
                                         const SolveSettings& settings);

// B <- E + rho K B, all rows at once from the previous B; stops when the residual
// |E + rho K B - B|, weighted by area, falls below the tolerance.
Solution solve_jacobi(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                      const SolveSettings& settings);
// Like Jacobi but each B_i uses the B_j already updated in this sweep (sequential).
Solution solve_gauss_seidel(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                            const SolveSettings& settings);
// (I - rho K) B = E by LU with partial pivoting per channel: exact up to rounding.
Solution solve_direct(const RadiosityProblem& problem, const FormFactorMatrix& matrix,
                      const SolveSettings& settings);
// Progressive refinement (thesis Alg. 3): shoot the element of largest unshot power; the
// column K_j,shooter is computed when first needed and cached while memory allows.
Solution solve_progressive(const RadiosityProblem& problem, const SolveSettings& settings);

}  // namespace radiosity
