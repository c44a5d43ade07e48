// The report's lines for the work a solve left out because the scene did not call for it.
#include "solve/skipped_effects.h"

#include <string>

namespace radiosity {

std::optional<SkippedEffect> unoccluded_pairs(long long unoccluded, long long tested,
                                              const char* pairs) {
  if (unoccluded == 0) return std::nullopt;
  return SkippedEffect{"pair visibility",
                       std::to_string(unoccluded) + " of " + std::to_string(tested) + " " + pairs +
                           ": no other polygon meets the shaft between them, V = 1 without rays"};
}

std::optional<SkippedEffect> black_receivers(const RadiosityProblem& problem) {
  size_t black = 0;
  for (size_t i = 0; i < problem.size(); ++i) black += !problem.reflects(i);
  if (black == 0) return std::nullopt;
  return SkippedEffect{"black receivers",
                       std::to_string(black) + " of " + std::to_string(problem.size()) +
                           " elements reflect nothing (rho 0): their form factors as receivers "
                           "are not computed"};
}

std::optional<SkippedEffect> grey_channels(const RadiosityProblem& problem) {
  if (!problem.grey()) return std::nullopt;
  return SkippedEffect{"colour",
                       "every reflectance and emission is grey: one channel shot and "
                       "copied to the other two"};
}

}  // namespace radiosity
