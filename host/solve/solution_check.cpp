// The check every solve passes before it is reported (see the header).
#include "solve/solution_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace radiosity {

namespace {

std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2e", value);
  return text;
}

std::string elements(long long count) {
  return std::to_string(count) + (count == 1 ? " element" : " elements");
}

}  // namespace

void check_solution(Solution& solution, double tolerance) {
  long long non_finite = 0, negative = 0;
  double brightest = 0.0, darkest = 0.0;
  for (const glm::dvec3& b : solution.radiosity) {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(b[c])) {
        ++non_finite;
        break;
      }
      brightest = std::max(brightest, b[c]);
      darkest = std::min(darkest, b[c]);
    }
  }
  for (const glm::dvec3& b : solution.radiosity) {
    if (std::min({b.x, b.y, b.z}) < -kNegativeRadiosityTolerance * brightest) ++negative;
  }
  std::string reason;
  if (non_finite > 0) {
    reason = "B is NaN or infinite at " + elements(non_finite);
  } else if (negative > 0) {
    reason = "B is negative at " + elements(negative) + " (down to " + scientific(darkest) +
             ", the largest B is " + scientific(brightest) + ")";
  } else if (!(solution.residual <= tolerance)) {
    reason = "the residual " + scientific(solution.residual) + " is above the tolerance " +
             scientific(tolerance);
    if (!solution.converged) {
      reason = std::to_string(solution.iterations) + " iterations reached the cap and " + reason +
               "; raise --max-iterations";
    }
  }
  if (reason.empty()) return;
  solution.converged = false;
  if (solution.not_converged_reason.empty()) solution.not_converged_reason = reason;
}

}  // namespace radiosity
