// The scene as the solvers see it: positions relative to the lowest corner of its bounding box
// in units of its size, and emission in units of its largest channel. The OpenCL backend holds
// them in float, whose 24 bits lose a scene far from the origin (the Cornell box shrunk to a
// unit box and offset by 1e5 came out 7% dark) and whose range loses a scene in small units
// (areas of 1e-40) and light in large or small ones (E = 3e38 overflowed to Inf, E = 1e-300
// underflowed to 0). B = E + rho F B is linear in E and the same under translation and scaling
// (B is per area, F has no unit), so restore() brings the solution back exactly.
//
// The lowest corner rather than the centre: a scene modelled from the origin (every scene in
// scenes/) keeps its coordinates' bits (but for the exponent), and so does the margin of the
// hierarchy's plane tolerance that grows with a node's distance from the origin
// (shared/hierarchical_link.h), which the CPU and the device were matched with; float keeps one
// bit less than about the centre. The length unit is a power of two, so that scaling is exact.
#pragma once

#include <glm/vec3.hpp>

#include "mesh/mesh.h"
#include "scene/scene.h"
#include "solve/solution.h"

namespace radiosity {

struct SceneNormalization {
  glm::dvec3 origin{0.0};      // the bounding box's lowest corner, in the scene's coordinates
  double length_unit = 1.0;    // 2^k, the box's longest side / 2^k in [0.5, 1)
  double emission_unit = 1.0;  // the largest emission channel (1 when nothing emits)

  explicit SceneNormalization(const Scene& scene);

  // A position of the scene in the solvers' coordinates, and back.
  glm::dvec3 local(const glm::dvec3& x) const { return (x - origin) / length_unit; }
  glm::dvec3 scene_point(const glm::dvec3& x) const { return x * length_unit + origin; }

  // A copy of the scene (or of a mesh of it) with positions (x - origin) / length_unit and
  // emission divided by its unit.
  Scene normalized(const Scene& scene) const;
  Mesh normalized(const Mesh& mesh) const;
  // B times the emission unit; positions (a hierarchy's leaves, its drawn links) and areas
  // back in the scene's coordinates.
  void restore(std::vector<glm::dvec3>& radiosity) const;
  void restore(Mesh& mesh) const;
  void restore(Solution& solution) const;
  void restore(HierarchicalResult& result) const;
};

}  // namespace radiosity
