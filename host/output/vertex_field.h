// The solved mesh as triangles with one radiosity per vertex, continuous from element to
// element: what Gouraud renders and the exported meshes (glTF, PLY) show.
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <vector>

#include "mesh/mesh.h"

namespace radiosity {

// A vertex's radiosity is the area-weighted mean of the elements that share its position and
// face the same way (normals within kSmoothingAngleDeg), so shading is smooth across elements
// and coplanar polygons but keeps corners sharp.
constexpr double kSmoothingAngleDeg = 10.0;

// Where the adaptive mesh of hierarchical radiosity puts small leaves beside a large one, their
// corners lie on the large leaf's edge (T-vertices). The large leaf's edge is split there: it
// shares those vertices and their values, and counts in their means, so neither a crack nor a
// jump of colour shows along the edge. Such an element is drawn as a fan of triangles from its
// centroid (valued at the mean of its corners); the others as before, a quad cut along its
// corners 0-2.
struct VertexField {
  std::vector<glm::dvec3> positions;
  std::vector<glm::dvec3> radiosity;  // per position
  std::vector<std::array<int, 3>> triangles;
  // Element i is triangles [first_triangle[i], first_triangle[i + 1]).
  std::vector<int> first_triangle;
  // The field vertex of each element corner: corner k of element i is corner_vertex[4 i + k].
  std::vector<int> corner_vertex;
  // How each vertex's radiosity follows from the elements': vertex v's is the sum over its
  // terms [first_term[v], first_term[v + 1]) of term_weight times the B of term_element, so
  // that a new B on the same mesh needs no new field (blend_radiosity).
  std::vector<int> first_term;
  std::vector<int> term_element;
  std::vector<double> term_weight;
};

// Throws std::invalid_argument when `element_radiosity` is not one value per element.
VertexField vertex_field(const Mesh& mesh, const std::vector<glm::dvec3>& element_radiosity);

// The radiosity of every vertex of `field` for `element_radiosity`, one value per element of
// the mesh the field was made of, on `threads` threads (0: all), the same for any number.
std::vector<glm::dvec3> blend_radiosity(const VertexField& field,
                                        const std::vector<glm::dvec3>& element_radiosity,
                                        int threads = 1);

// The field's radiosity at every mesh vertex (at the corner it is of its element).
std::vector<glm::dvec3> vertex_radiosity(const Mesh& mesh,
                                         const std::vector<glm::dvec3>& element_radiosity);

}  // namespace radiosity
