// Making a face of an OBJ file into polygons the mesher takes: planar, convex, with area.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

namespace radiosity {

// A vertex may leave the polygon's plane by this fraction of the polygon's size (measured
// data such as the Cornell box's left wall is warped by about 0.1%).
constexpr double kPlanarityTolerance = 1e-2;
// Polygons whose area is below this fraction of their squared size are degenerate.
constexpr double kDegenerateAreaFraction = 1e-12;

struct CleanedFace {
  std::vector<std::vector<glm::dvec3>> polygons;  // none: the face has no area
  bool merged_corners = false;                    // consecutive corners at one place were merged
  bool triangulated = false;  // concave or not planar: ear-clipped into triangles
};

// The face as one planar convex polygon where it is one, else as triangles of the same area.
CleanedFace cleaned_face(std::vector<glm::dvec3> corners);

}  // namespace radiosity
