// Mesh: the input polygons subdivided uniformly into triangle and quad elements.
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <vector>

#include "scene/scene.h"

namespace radiosity {

// A planar convex element, a triangle (corner_count 3) or a quad (4) cut from one input polygon.
// Corners index Mesh::vertices, counter-clockwise about the normal.
struct Element {
  int surface = 0;  // index of the input polygon it was cut from
  int corner_count = 0;
  std::array<int, 4> corners{};
  glm::dvec3 centroid{0.0};
  glm::dvec3 normal{0.0};  // the plane normal of its input polygon
  double area = 0.0;
};

struct Mesh {
  std::vector<glm::dvec3> vertices;  // shared by the elements of one input polygon
  std::vector<Element> elements;

  glm::dvec3 corner(const Element& e, int k) const { return vertices[e.corners[k]]; }
  // The point at parameters (u, v) in [0,1]^2 (ff_point_on: bilinear on quads, folded square
  // on triangles).
  glm::dvec3 point_on(const Element& e, double u, double v) const;
};

// The longest element edge used when the user gives none: a fixed fraction of the scene's
// bounding-box diagonal, so the default mesh does not depend on the scene's units.
constexpr double kDefaultMaxEdgeFraction = 1.0 / 20.0;
double default_max_edge(const Scene& scene);

// Subdivides every polygon so that no element edge is longer than max_edge: triangles into n^2
// triangles, quads into an nu x nv grid, n-gons (n > 4) into a fan of triangles from their
// first vertex with one n for the whole fan so shared fan edges share vertices.
Mesh build_mesh(const Scene& scene, double max_edge);

}  // namespace radiosity
