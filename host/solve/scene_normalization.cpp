// The scene relative to its bounding box and its largest emission (see the header).
#include "solve/scene_normalization.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <limits>

namespace radiosity {

SceneNormalization::SceneNormalization(const Scene& scene) {
  glm::dvec3 lower(std::numeric_limits<double>::infinity());
  glm::dvec3 upper = -lower;
  for (const Polygon& p : scene.polygons) {
    for (const glm::dvec3& v : p.vertices) {
      lower = glm::min(lower, v);
      upper = glm::max(upper, v);
    }
  }
  if (!scene.polygons.empty()) {
    origin = lower;
    const glm::dvec3 size = upper - lower;
    const double longest = std::max({size.x, size.y, size.z});
    if (longest > 0.0) {
      int exponent = 0;
      std::frexp(longest, &exponent);
      length_unit = std::ldexp(1.0, exponent);
    }
  }
  double brightest = 0.0;
  for (const Material& m : scene.materials) {
    brightest = std::max({brightest, m.emission.x, m.emission.y, m.emission.z});
  }
  if (brightest > 0.0) emission_unit = brightest;
}

Scene SceneNormalization::normalized(const Scene& scene) const {
  Scene moved = scene;
  for (Polygon& p : moved.polygons) {
    for (glm::dvec3& v : p.vertices) v = local(v);
  }
  for (Material& m : moved.materials) m.emission /= emission_unit;
  if (moved.camera) {
    moved.camera->eye = local(moved.camera->eye);
    moved.camera->target = local(moved.camera->target);
  }
  return moved;
}

Mesh SceneNormalization::normalized(const Mesh& mesh) const {
  Mesh moved = mesh;
  for (glm::dvec3& v : moved.vertices) v = local(v);
  for (Element& e : moved.elements) {
    e.centroid = local(e.centroid);
    e.area /= length_unit * length_unit;
  }
  return moved;
}

void SceneNormalization::restore(std::vector<glm::dvec3>& radiosity) const {
  for (glm::dvec3& b : radiosity) b *= emission_unit;
}

void SceneNormalization::restore(Mesh& mesh) const {
  for (glm::dvec3& v : mesh.vertices) v = scene_point(v);
  for (Element& e : mesh.elements) {
    e.centroid = scene_point(e.centroid);
    e.area *= length_unit * length_unit;
  }
}

void SceneNormalization::restore(Solution& solution) const { restore(solution.radiosity); }

void SceneNormalization::restore(HierarchicalResult& result) const {
  restore(result.solution);
  restore(result.leaves);
  for (LinkSegment& link : result.links_of_leaf) {
    link.receiver = scene_point(link.receiver);
    link.sender = scene_point(link.sender);
  }
}

}  // namespace radiosity
