// The solved mesh as an exported file holds it: the vertex field in float, each vertex with its
// linear radiance and its tone-mapped colour.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "mesh/mesh.h"
#include "output/vertex_field.h"

namespace radiosity {

struct ExportedMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> radiance;  // B / pi, linear, as in an EXR picture
  // radiance times exposure_scale, clipped to [0, 1]: linear, as glTF's COLOR_0 is; sRGB-encode
  // it for formats whose colours are shown as stored (PLY).
  std::vector<glm::vec3> colour;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  // The automatic exposure (the lit area's 95th percentile luminance to 0.9, as a PNG's lit
  // pixels) times 2^exposure_stops.
  double exposure_scale = 1.0;
};

ExportedMesh exported_mesh(const Mesh& mesh, const std::vector<glm::dvec3>& element_radiosity,
                           double exposure_stops);
// The same from `field`, the vertex field of `mesh` (vertex_field).
ExportedMesh exported_mesh(const Mesh& mesh, const VertexField& field,
                           const std::vector<glm::dvec3>& element_radiosity,
                           double exposure_stops);
// The radiance and colour of every vertex of `out`, exported from `field`, anew for a new B of
// the same mesh, at out.exposure_scale, blended on `threads` threads (0: all).
void set_vertex_radiance(ExportedMesh& out, const VertexField& field,
                         const std::vector<glm::dvec3>& element_radiosity, int threads);

}  // namespace radiosity
