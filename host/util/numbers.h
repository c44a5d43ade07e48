// Numbers the host code shares: pi, and the channel sum that power and refinement are measured by.
#pragma once

#include <glm/vec3.hpp>

namespace radiosity {

constexpr double kPi = 3.14159265358979323846;

// Red + green + blue: the scalar that power sums and refinement thresholds compare.
inline double channel_sum(const glm::dvec3& v) { return v.x + v.y + v.z; }

}  // namespace radiosity
