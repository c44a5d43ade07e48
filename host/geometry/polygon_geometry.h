// Geometry of planar polygons: Newell normal, area, centroid, fan edges.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

namespace radiosity {

// Newell's method: twice the vector area; robust for any planar (or nearly planar) polygon.
glm::dvec3 polygon_area_vector(const std::vector<glm::dvec3>& v);
// The unit normal (counter-clockwise winding), or zero for a degenerate polygon.
glm::dvec3 polygon_normal(const std::vector<glm::dvec3>& v);
double polygon_area(const std::vector<glm::dvec3>& v);
// Area-weighted centroid of the fan triangles from the first vertex.
glm::dvec3 polygon_centroid(const std::vector<glm::dvec3>& v);
// The vertices moved along the normal onto the plane through the centroid.
std::vector<glm::dvec3> projected_onto_plane(const std::vector<glm::dvec3>& v);
// Longest edge of the fan triangulation from the first vertex (diagonals included).
double fan_longest_edge(const std::vector<glm::dvec3>& v);

}  // namespace radiosity
