// The per-phase totals of a hierarchical solve, as both solvers report them.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "solve/solution.h"

namespace radiosity {

// Sets timings["refine"], ["form_factors"], ["visibility"], ["gather"] and ["push_pull"] to the
// sums over `iterations`.
void sum_phase_timings(const std::vector<IterationStats>& iterations,
                       std::map<std::string, double>& timings);

}  // namespace radiosity
