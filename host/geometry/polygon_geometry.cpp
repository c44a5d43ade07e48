// Geometry of planar polygons: Newell normal, area, centroid, fan edges.
#include "geometry/polygon_geometry.h"

#include <algorithm>
#include <glm/geometric.hpp>

namespace radiosity {

glm::dvec3 polygon_area_vector(const std::vector<glm::dvec3>& v) {
  glm::dvec3 sum(0.0);
  for (size_t k = 0; k < v.size(); ++k) sum += glm::cross(v[k], v[(k + 1) % v.size()]);
  return sum;
}

glm::dvec3 polygon_normal(const std::vector<glm::dvec3>& v) {
  const glm::dvec3 a = polygon_area_vector(v);
  const double length = glm::length(a);
  return length > 0.0 ? a / length : glm::dvec3(0.0);
}

double polygon_area(const std::vector<glm::dvec3>& v) {
  return 0.5 * glm::length(polygon_area_vector(v));
}

glm::dvec3 polygon_centroid(const std::vector<glm::dvec3>& v) {
  glm::dvec3 weighted(0.0);
  double total = 0.0;
  for (size_t k = 1; k + 1 < v.size(); ++k) {
    const double area = 0.5 * glm::length(glm::cross(v[k] - v[0], v[k + 1] - v[0]));
    weighted += area * (v[0] + v[k] + v[k + 1]) / 3.0;
    total += area;
  }
  if (total > 0.0) return weighted / total;
  glm::dvec3 mean(0.0);
  for (const glm::dvec3& p : v) mean += p;
  return mean / double(v.size());
}

std::vector<glm::dvec3> projected_onto_plane(const std::vector<glm::dvec3>& v) {
  const glm::dvec3 normal = polygon_normal(v);
  const glm::dvec3 centroid = polygon_centroid(v);
  std::vector<glm::dvec3> projected;
  for (const glm::dvec3& p : v) projected.push_back(p - glm::dot(normal, p - centroid) * normal);
  return projected;
}

double fan_longest_edge(const std::vector<glm::dvec3>& v) {
  double longest = 0.0;
  for (size_t k = 1; k < v.size(); ++k) {
    longest =
        std::max({longest, glm::length(v[k] - v[0]), glm::length(v[(k + 1) % v.size()] - v[k])});
  }
  return longest;
}

}  // namespace radiosity
