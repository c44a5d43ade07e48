// Solution: the radiosity of every element and the statistics of the solve that produced it.
#pragma once

#include <glm/vec3.hpp>
#include <map>
#include <string>
#include <vector>

namespace radiosity {

// An effect the scene did not call for, so the solver left it out, and why.
struct SkippedEffect {
  std::string effect;
  std::string reason;
};

struct Solution {
  std::vector<glm::dvec3> radiosity;  // B per element (W/m^2 in the scene's units)
  int iterations = 0;                 // sweeps (Jacobi, Gauss-Seidel) or shots (progressive)
  bool converged = false;
  double residual = 0.0;  // relative: unconverged power over emitted power
  long long links = 0;    // interacting element pairs (non-zero form factors)
  std::map<std::string, double> timings_s;
  std::vector<SkippedEffect> skipped;
};

}  // namespace radiosity
