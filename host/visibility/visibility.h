// Visibility between elements: the unoccluded fraction of stratified rays between them.
#pragma once

#include "mesh/mesh.h"
#include "scene/scene.h"
#include "util/spread_counter.h"
#include "visibility/bvh.h"
#include "visibility/pair_occluders.h"

namespace radiosity {

// Rays per element pair when the user gives none; partial shadows get 1/16 steps.
constexpr int kDefaultVisibilityRays = 16;
constexpr int kMaxVisibilityRays = 1024;

// False when no polygon can block a ray between two others: every polygon lies on the front
// side of every other polygon's plane (the inside of a convex room, two facing plates).
bool polygons_can_occlude(const Scene& scene);

class ElementVisibility {
 public:
  // rays > 0; the BVH (and `occluders`, built on it) must outlive this object. With
  // `occluders`, a pair whose shaft holds no other polygon gets V = 1 without rays and the rest
  // test their rays against the pair's candidates; without, every ray goes through the BVH.
  ElementVisibility(const Mesh& mesh, const PolygonBvh& bvh, int rays,
                    const PairOccluders* occluders = nullptr);

  // The fraction of `rays` segments between the two elements that no other polygon blocks.
  // Sample points are n-rooks stratified on each element (shared/sampling.h), drawn from the
  // unordered pair, so
  // between(a, b) == between(b, a) and runs repeat bit for bit.
  double between(int a, int b) const;

  // Calls of between() so far, and those answered without rays.
  long long pairs_tested() const { return pairs_tested_.total(); }
  long long pairs_unoccluded() const { return pairs_unoccluded_.total(); }

 private:
  const Mesh& mesh_;
  const PolygonBvh& bvh_;
  int rays_;
  const PairOccluders* occluders_;
  mutable SpreadCounter pairs_tested_, pairs_unoccluded_;  // under the pair's lower index
};

}  // namespace radiosity
