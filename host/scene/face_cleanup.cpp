// Making a face of an OBJ file into polygons the mesher takes: planar, convex, with area.
#include "scene/face_cleanup.h"

#include <cmath>
#include <glm/geometric.hpp>

#include "geometry/polygon_geometry.h"
#include "scene/ear_clipping.h"

namespace radiosity {

namespace {

// The diagonal of the bounding box: the face's size, for tolerances.
double size_of(const std::vector<glm::dvec3>& v) {
  glm::dvec3 low = v[0], high = v[0];
  for (const glm::dvec3& p : v) {
    low = glm::min(low, p);
    high = glm::max(high, p);
  }
  return glm::length(high - low);
}

bool planar(const std::vector<glm::dvec3>& v, double size) {
  const glm::dvec3 normal = polygon_normal(v);
  const glm::dvec3 centroid = polygon_centroid(v);
  for (const glm::dvec3& p : v) {
    if (std::abs(glm::dot(normal, p - centroid)) > kPlanarityTolerance * size) return false;
  }
  return true;
}

bool convex(const std::vector<glm::dvec3>& v, double size) {
  const glm::dvec3 normal = polygon_normal(v);
  const size_t n = v.size();
  for (size_t k = 0; k < n; ++k) {
    const glm::dvec3 turn = glm::cross(v[(k + 1) % n] - v[k], v[(k + 2) % n] - v[(k + 1) % n]);
    if (glm::dot(turn, normal) < -1e-9 * size * size) return false;
  }
  return true;
}

}  // namespace

CleanedFace cleaned_face(std::vector<glm::dvec3> corners) {
  CleanedFace face;
  const double size = size_of(corners);
  std::vector<glm::dvec3> merged;
  for (const glm::dvec3& p : corners) {
    if (merged.empty() || glm::length(p - merged.back()) > 1e-12 * size) merged.push_back(p);
  }
  while (merged.size() > 1 && glm::length(merged.front() - merged.back()) <= 1e-12 * size) {
    merged.pop_back();
  }
  face.merged_corners = merged.size() != corners.size();
  if (merged.size() < 3 || !(polygon_area(merged) > kDegenerateAreaFraction * size * size)) {
    return face;
  }
  if (planar(merged, size) && convex(merged, size)) {
    face.polygons.push_back(std::move(merged));
    return face;
  }
  face.triangulated = true;
  for (const auto& [a, b, c] : ear_clipped(merged)) {
    std::vector<glm::dvec3> triangle = {merged[a], merged[b], merged[c]};
    if (polygon_area(triangle) > kDegenerateAreaFraction * size * size) {
      face.polygons.push_back(std::move(triangle));
    }
  }
  return face;
}

}  // namespace radiosity
