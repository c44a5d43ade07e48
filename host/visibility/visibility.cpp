// Visibility between elements: the unoccluded fraction of stratified rays between them.
#include "visibility/visibility.h"

#include <algorithm>
#include <array>
#include <glm/geometric.hpp>

#include "geometry/polygon_geometry.h"
#include "shared/sampling.h"

namespace radiosity {

bool polygons_can_occlude(const Scene& scene) {
  std::vector<glm::dvec3> normals, origins;
  double extent = 0.0;
  for (const Polygon& p : scene.polygons) {
    normals.push_back(polygon_normal(p.vertices));
    origins.push_back(p.vertices[0]);
    for (const glm::dvec3& v : p.vertices) extent = std::max(extent, glm::length(v - origins[0]));
  }
  const double tolerance = 1e-9 * extent;
  for (size_t a = 0; a < scene.polygons.size(); ++a) {
    for (const Polygon& other : scene.polygons) {
      for (const glm::dvec3& v : other.vertices) {
        if (glm::dot(normals[a], v - origins[a]) < -tolerance) return true;
      }
    }
  }
  return false;
}

ElementVisibility::ElementVisibility(const Mesh& mesh, const PolygonBvh& bvh, int rays,
                                     const PairOccluders* occluders)
    : mesh_(mesh), bvh_(bvh), rays_(rays), occluders_(occluders) {}

double ElementVisibility::between(int a, int b) const {
  const Element& e_a = mesh_.elements[a];
  const Element& e_b = mesh_.elements[b];
  // Side 0 of the pair is the lower index, whichever order the caller uses.
  const Element& low = a < b ? e_a : e_b;
  const Element& high = a < b ? e_b : e_a;
  const int low_index = std::min(a, b);
  pairs_tested_.add(low_index);
  std::array<glm::dvec3, kMaxPairCorners> corners;
  int corner_count = 0;
  for (const Element* e : {&low, &high}) {
    for (int k = 0; k < e->corner_count; ++k) corners[corner_count++] = mesh_.corner(*e, k);
  }
  Blockers blockers;
  const int count = occluders_ ? occluders_->possible_blockers(corners.data(), corner_count,
                                                               low.surface, high.surface, blockers)
                               : kMaxBlockers + 1;
  if (count == 0) {
    pairs_unoccluded_.add(low_index);
    return 1.0;
  }
  const vs_u64 seed = vs_pair_seed(a, b);
  const vs_u32 n = static_cast<vs_u32>(rays_);
  int unblocked = 0;
  const vs_rooks rooks[2] = {vs_rook_pattern(seed, 0, n), vs_rook_pattern(seed, 1, n)};
  for (vs_u32 k = 0; k < n; ++k) {
    float u_low, v_low, u_high, v_high;
    vs_sample_pair(seed, rooks, k, n, &u_low, &v_low, &u_high, &v_high);
    const glm::dvec3 from = mesh_.point_on(low, u_low, v_low);
    const glm::dvec3 to = mesh_.point_on(high, u_high, v_high);
    unblocked += occluders_
                     ? !occluders_->blocked(from, to, low.surface, high.surface, blockers, count)
                     : !bvh_.occluded(from, to, low.surface, high.surface);
  }
  return static_cast<double>(unblocked) / rays_;
}

}  // namespace radiosity
