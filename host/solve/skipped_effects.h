// The report's lines for the work a solve left out because the scene did not call for it.
#pragma once

#include <optional>

#include "solve/problem.h"
#include "solve/solution.h"

namespace radiosity {

// Pairs (element pairs or hierarchical links) whose V was 1 without rays, of those tested;
// none when no pair was.
std::optional<SkippedEffect> unoccluded_pairs(long long unoccluded, long long tested,
                                              const char* pairs);

// The receivers whose row of form factors the CPU's full matrix and shooting leave out: those
// that reflect nothing. None when every element reflects.
std::optional<SkippedEffect> black_receivers(const RadiosityProblem& problem);

// The channels CPU shooting leaves out: two of three where every rho and E is grey. None where
// some colour is not.
std::optional<SkippedEffect> grey_channels(const RadiosityProblem& problem);

}  // namespace radiosity
