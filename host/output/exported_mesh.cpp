// The solved mesh as an exported file holds it.
#include "output/exported_mesh.h"

#include <stdexcept>

#include "output/tone_map.h"
#include "output/vertex_field.h"
#include "util/numbers.h"

namespace radiosity {

namespace {
}  // namespace

ExportedMesh exported_mesh(const Mesh& mesh, const std::vector<glm::dvec3>& element_radiosity,
                           double exposure_stops) {
  const VertexField field = vertex_field(mesh, element_radiosity);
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
  for (std::size_t v = 0; v < field.positions.size(); ++v) {
    const glm::dvec3 radiance = field.radiosity[v] / kPi;
    out.positions.emplace_back(field.positions[v]);
    out.radiance.emplace_back(radiance);
    out.colour.emplace_back(exposed(radiance.x, out.exposure_scale),
                            exposed(radiance.y, out.exposure_scale),
                            exposed(radiance.z, out.exposure_scale));
  }
  for (const std::array<int, 3>& t : field.triangles) {
    out.triangles.push_back({static_cast<std::uint32_t>(t[0]), static_cast<std::uint32_t>(t[1]),
                             static_cast<std::uint32_t>(t[2])});
  }
  return out;
}

}  // namespace radiosity
