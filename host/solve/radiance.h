// Radiance per element as the solvers carry it: all three channels (glm::dvec3), or one that
// stands for three equal ones (double) where every rho and E of the scene is grey.
#pragma once

#include <cmath>
#include <glm/vec3.hpp>
#include <vector>

namespace radiosity {

// |r| + |g| + |b|, added in the same order for one grey channel as for three.
inline double magnitude_sum(const glm::dvec3& x) {
  return std::abs(x.x) + std::abs(x.y) + std::abs(x.z);
}
inline double magnitude_sum(double grey) {
  const double a = std::abs(grey);
  return a + a + a;
}

// r + g + b, likewise.
inline double power_sum(const glm::dvec3& x) { return x.x + x.y + x.z; }
inline double power_sum(double grey) { return grey + grey + grey; }

// Per-element colours as the solver's Radiance (a grey one keeps its first channel), and back.
template <typename Radiance>
std::vector<Radiance> as_radiance(const std::vector<glm::dvec3>& colours);
template <>
inline std::vector<glm::dvec3> as_radiance(const std::vector<glm::dvec3>& colours) {
  return colours;
}
template <>
inline std::vector<double> as_radiance(const std::vector<glm::dvec3>& colours) {
  std::vector<double> grey(colours.size());
  for (size_t i = 0; i < colours.size(); ++i) grey[i] = colours[i].x;
  return grey;
}
inline const std::vector<glm::dvec3>& as_colours(const std::vector<glm::dvec3>& colours) {
  return colours;
}
inline std::vector<glm::dvec3> as_colours(const std::vector<double>& grey) {
  return std::vector<glm::dvec3>(grey.begin(), grey.end());
}

}  // namespace radiosity
