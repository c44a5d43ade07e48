// Triangulating a concave or non-planar polygon by ear clipping in its best-fit plane.
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <vector>

namespace radiosity {

// Triangles (indices into `polygon`, counter-clockwise about its Newell normal) that cover a
// simple polygon exactly, keyhole polygons (a hole joined by a doubled edge) included; corners
// in line with their neighbours are dropped. A self-intersecting polygon still gets triangles,
// though they may overlap.
std::vector<std::array<int, 3>> ear_clipped(const std::vector<glm::dvec3>& polygon);

}  // namespace radiosity
