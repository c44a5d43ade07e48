// The check every solve passes before it is reported: no wrong answer is called converged.
#pragma once

#include "solve/solution.h"

namespace radiosity {

// B below this fraction of the largest B is negative beyond rounding (float on a device keeps
// about 7 digits, and an iteration's last ambient step may take a dark element below zero by
// less than its tolerance).
constexpr double kNegativeRadiosityTolerance = 1e-6;

// Marks the solution not converged, with the reason, when B holds NaN or Inf, when B is
// negative beyond rounding, or when the residual is not within the tolerance (a NaN residual
// included); a solve that stopped at its iteration cap gets that as its reason.
void check_solution(Solution& solution, double tolerance);

}  // namespace radiosity
