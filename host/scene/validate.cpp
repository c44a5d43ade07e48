// Validation of scene data: polygons must be planar, convex and non-degenerate; materials physical.
#include "scene/validate.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <sstream>

#include "mesh/polygon_geometry.h"
#include "scene/input_error.h"

namespace radiosity {

namespace {
std::string format(const glm::dvec3& v) {
  std::ostringstream out;
  out << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return out.str();
}
}  // namespace

void validate_polygon(const Polygon& polygon, const std::string& where) {
  const std::vector<glm::dvec3>& v = polygon.vertices;
  const size_t n = v.size();
  if (n < 3) {
    throw InputError(where,
                     "face has " + std::to_string(n) + " vertices; a polygon needs at least 3");
  }
  double diameter = 0.0;
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = a + 1; b < n; ++b) diameter = std::max(diameter, glm::length(v[a] - v[b]));
  }
  for (size_t k = 0; k < n; ++k) {
    if (glm::length(v[(k + 1) % n] - v[k]) <= 1e-12 * diameter) {
      throw InputError(where, "degenerate face: vertex " + std::to_string(k + 1) + " and vertex " +
                                  std::to_string((k + 1) % n + 1) + " coincide at " + format(v[k]));
    }
  }
  const double area = polygon_area(v);
  if (!(area > kDegenerateAreaFraction * diameter * diameter)) {
    throw InputError(where, "degenerate face: its area is zero (collinear vertices)");
  }
  const glm::dvec3 normal = polygon_normal(v);
  const glm::dvec3 centroid = polygon_centroid(v);
  for (size_t k = 0; k < n; ++k) {
    const double distance = std::abs(glm::dot(normal, v[k] - centroid));
    if (distance > kPlanarityTolerance * diameter) {
      std::ostringstream what;
      what << "non-planar face: vertex " << k + 1 << " is " << distance
           << " from the face's plane, more than " << kPlanarityTolerance * 100
           << "% of its size; split it into triangles";
      throw InputError(where, what.str());
    }
  }
  for (size_t k = 0; k < n; ++k) {
    const glm::dvec3 turn = glm::cross(v[(k + 1) % n] - v[k], v[(k + 2) % n] - v[(k + 1) % n]);
    if (glm::dot(turn, normal) < -1e-9 * diameter * diameter) {
      throw InputError(where, "non-convex face: it turns the other way at vertex " +
                                  std::to_string((k + 1) % n + 1) +
                                  "; split it into convex polygons");
    }
  }
}

void validate_material(const Material& material, const std::string& reflectance_where,
                       const std::string& emission_where) {
  const std::string name = "material '" + material.name + "': ";
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(material.reflectance[c])) {
      throw InputError(reflectance_where, name + "Kd must be finite numbers");
    }
    if (!std::isfinite(material.emission[c])) {
      throw InputError(emission_where, name + "Ke must be finite numbers");
    }
    if (material.reflectance[c] < 0.0 || material.reflectance[c] > 1.0) {
      throw InputError(reflectance_where,
                       name + "Kd " + format(material.reflectance) +
                           " is not a reflectance: each channel must lie in [0, 1]");
    }
    if (material.emission[c] < 0.0) {
      throw InputError(emission_where, name + "Ke " + format(material.emission) +
                                           " is negative: emitted radiosity must be >= 0");
    }
  }
}

}  // namespace radiosity
