// The scene relative to its bounding box's lowest corner and its largest emission (see the
// header).
#include "solve/scene_normalization.h"

#include <algorithm>
#include <glm/common.hpp>
#include <limits>

namespace radiosity {

SceneNormalization::SceneNormalization(const Scene& scene) {
  glm::dvec3 lower(std::numeric_limits<double>::infinity());
  for (const Polygon& p : scene.polygons) {
    for (const glm::dvec3& v : p.vertices) lower = glm::min(lower, v);
  }
  if (!scene.polygons.empty()) origin = lower;
  double brightest = 0.0;
  for (const Material& m : scene.materials) {
    brightest = std::max({brightest, m.emission.x, m.emission.y, m.emission.z});
  }
  if (brightest > 0.0) emission_unit = brightest;
}

Scene SceneNormalization::normalized(const Scene& scene) const {
  Scene moved = scene;
  for (Polygon& p : moved.polygons) {
    for (glm::dvec3& v : p.vertices) v -= origin;
  }
  for (Material& m : moved.materials) m.emission /= emission_unit;
  if (moved.camera) {
    moved.camera->eye -= origin;
    moved.camera->target -= origin;
  }
  return moved;
}

Mesh SceneNormalization::normalized(const Mesh& mesh) const {
  Mesh moved = mesh;
  for (glm::dvec3& v : moved.vertices) v -= origin;
  for (Element& e : moved.elements) e.centroid -= origin;
  return moved;
}

void SceneNormalization::restore(Solution& solution) const {
  for (glm::dvec3& b : solution.radiosity) b *= emission_unit;
}

void SceneNormalization::restore(HierarchicalResult& result) const {
  restore(result.solution);
  for (glm::dvec3& v : result.leaves.vertices) v += origin;
  for (Element& e : result.leaves.elements) e.centroid += origin;
  for (LinkSegment& link : result.links_of_leaf) {
    link.receiver += origin;
    link.sender += origin;
  }
}

}  // namespace radiosity
