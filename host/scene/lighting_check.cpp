// Whether a scene can be lit at all: some emitter, and one facing some other geometry.
#include "scene/lighting_check.h"

#include <glm/geometric.hpp>

#include "geometry/polygon_geometry.h"

namespace radiosity {

namespace {

// Whether any vertex of another polygon lies in front of the emitter's plane. The bounding box
// of all vertices answers most scenes at once: if none of its corners is in front, no vertex is.
bool faces_something(const Scene& scene, size_t emitter, const glm::dvec3& low,
                     const glm::dvec3& high) {
  const std::vector<glm::dvec3>& v = scene.polygons[emitter].vertices;
  const glm::dvec3 normal = polygon_normal(v);
  const glm::dvec3 centroid = polygon_centroid(v);
  const double size = glm::length(high - low);
  const auto in_front = [&](const glm::dvec3& p) {
    return glm::dot(normal, p - centroid) > 1e-9 * size;
  };
  bool box_in_front = false;
  for (int corner = 0; corner < 8; ++corner) {
    box_in_front |= in_front(
        {corner & 1 ? high.x : low.x, corner & 2 ? high.y : low.y, corner & 4 ? high.z : low.z});
  }
  if (!box_in_front) return false;
  for (size_t i = 0; i < scene.polygons.size(); ++i) {
    if (i == emitter) continue;
    for (const glm::dvec3& p : scene.polygons[i].vertices) {
      if (in_front(p)) return true;
    }
  }
  return false;
}

}  // namespace

std::vector<std::string> lighting_problems(const Scene& scene, const std::string& where) {
  std::vector<size_t> emitters;
  glm::dvec3 low(0.0), high(0.0);
  bool first = true;
  for (size_t i = 0; i < scene.polygons.size(); ++i) {
    if (scene.material_of(scene.polygons[i]).emits()) emitters.push_back(i);
    for (const glm::dvec3& p : scene.polygons[i].vertices) {
      low = first ? p : glm::min(low, p);
      high = first ? p : glm::max(high, p);
      first = false;
    }
  }
  if (emitters.empty()) {
    return {where +
            ": no material emits light (Ke); the result is black: give one a Ke in its "
            ".mtl, or in the JSON scene's \"materials\""};
  }
  for (const size_t e : emitters) {
    if (faces_something(scene, e, low, high)) return {};
  }
  return {where +
          ": every emitter faces away from the rest of the scene (its front, where its "
          "normal points, sees no geometry); the result is black but for the emitters: "
          "reverse an emitter's vertex order to turn it over"};
}

}  // namespace radiosity
