// The solved mesh as an exported file holds it.
#include "output/exported_mesh.h"

#include <stdexcept>

#include "output/tone_map.h"
#include "output/vertex_field.h"
#include "util/numbers.h"

namespace radiosity {

namespace {

// Radiance B / pi and its colour at out.exposure_scale, per vertex.
void set_radiance(ExportedMesh& out, const std::vector<glm::dvec3>& vertex_radiosity) {
  out.radiance.resize(vertex_radiosity.size());
  out.colour.resize(vertex_radiosity.size());
  for (std::size_t v = 0; v < vertex_radiosity.size(); ++v) {
    const glm::dvec3 radiance = vertex_radiosity[v] / kPi;
    out.radiance[v] = radiance;
    out.colour[v] = {exposed(radiance.x, out.exposure_scale),
                     exposed(radiance.y, out.exposure_scale),
                     exposed(radiance.z, out.exposure_scale)};
  }
}

}  // namespace

ExportedMesh exported_mesh(const Mesh& mesh, const std::vector<glm::dvec3>& element_radiosity,
                           double exposure_stops) {
  return exported_mesh(mesh, vertex_field(mesh, element_radiosity), element_radiosity,
                       exposure_stops);
}

ExportedMesh exported_mesh(const Mesh& mesh, const VertexField& field,
                           const std::vector<glm::dvec3>& element_radiosity,
                           double exposure_stops) {
  if (field.positions.size() > UINT32_MAX) {
    throw std::runtime_error("the mesh has more vertices than 32-bit indices can number");
  }
  std::vector<glm::dvec3> element_radiance;
  std::vector<double> area;
  for (std::size_t i = 0; i < mesh.elements.size(); ++i) {
    element_radiance.push_back(element_radiosity[i] / kPi);
    area.push_back(mesh.elements[i].area);
  }
  ExportedMesh out;
  out.exposure_scale = exposure_scale(area_key_luminance(element_radiance, area), exposure_stops);
  out.positions.assign(field.positions.begin(), field.positions.end());
  set_radiance(out, field.radiosity);
  for (const std::array<int, 3>& t : field.triangles) {
    out.triangles.push_back({static_cast<std::uint32_t>(t[0]), static_cast<std::uint32_t>(t[1]),
                             static_cast<std::uint32_t>(t[2])});
  }
  return out;
}

void set_vertex_radiance(ExportedMesh& out, const VertexField& field,
                         const std::vector<glm::dvec3>& element_radiosity, int threads) {
  set_radiance(out, blend_radiosity(field, element_radiosity, threads));
}

}  // namespace radiosity
