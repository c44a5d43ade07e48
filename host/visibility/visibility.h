// Visibility between elements: the unoccluded fraction of stratified rays between them.
#pragma once

#include "mesh/mesh.h"
#include "scene/scene.h"
#include "visibility/bvh.h"

namespace radiosity {

// Rays per element pair when the user gives none; partial shadows get 1/16 steps.
constexpr int kDefaultVisibilityRays = 16;
constexpr int kMaxVisibilityRays = 1024;

// False when no polygon can block a ray between two others: every polygon lies on the front
// side of every other polygon's plane (the inside of a convex room, two facing plates).
bool polygons_can_occlude(const Scene& scene);

class ElementVisibility {
 public:
  // rays > 0; the BVH must outlive this object.
  ElementVisibility(const Mesh& mesh, const PolygonBvh& bvh, int rays);

  // The fraction of `rays` segments between the two elements that no other polygon blocks.
  // Sample points are n-rooks stratified on each element (shared/sampling.h), drawn from the
  // unordered pair, so
  // between(a, b) == between(b, a) and runs repeat bit for bit.
  double between(int a, int b) const;

 private:
  const Mesh& mesh_;
  const PolygonBvh& bvh_;
  int rays_;
};

}  // namespace radiosity
