// Shaft culling: the polygons that may block a segment between two convex pieces of surface.
#pragma once

#include <array>
#include <glm/common.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <vector>

#include "scene/scene.h"
#include "visibility/bvh.h"

namespace radiosity {

// A pair's rays are tested against its culled candidate occluders when they are at most this
// many, and through the whole BVH otherwise.
constexpr int kMaxBlockers = 32;
// The corners of two elements or nodes (quads or triangles) together.
constexpr int kMaxPairCorners = 8;

struct Box {
  glm::dvec3 lower{std::numeric_limits<double>::infinity()};
  glm::dvec3 upper{-std::numeric_limits<double>::infinity()};
  void include(const glm::dvec3& p) {
    lower = glm::min(lower, p);
    upper = glm::max(upper, p);
  }
  bool overlaps(const glm::dvec3& other_lower, const glm::dvec3& other_upper) const {
    return lower.x <= other_upper.x && other_lower.x <= upper.x && lower.y <= other_upper.y &&
           other_lower.y <= upper.y && lower.z <= other_upper.z && other_lower.z <= upper.z;
  }
};

// A polygon as a possible occluder: its bounding box and its plane, thick enough to hold a
// warped polygon's vertices.
struct Occluder {
  Box box;
  glm::dvec3 normal{0.0};
  double offset = 0.0;  // dot(normal, x) on the plane
  double thickness = 0.0;
};

using Blockers = std::array<int, kMaxBlockers>;

// The occluders of the scene whose BVH it is given (Haines and Wallace's shaft culling, with
// the shaft's bounding box and each occluder's plane as the separating tests).
class PairOccluders {
 public:
  // The BVH must be built from `polygons` and outlive this object.
  PairOccluders(const std::vector<Polygon>& polygons, const PolygonBvh& bvh);

  // Lists in `out` the polygons other than skip_a and skip_b (the pair's own) that may cross a
  // segment between two points of the convex hull of `corners`, and returns their number (above
  // kMaxBlockers: too many to list, test them all). A polygon cannot cross such a segment when
  // it misses the hull's bounding box or when its plane has every corner on one side. Exact in
  // that direction: rays find nothing in the polygons left out, so 0 means V = 1.
  int possible_blockers(const glm::dvec3* corners, int corner_count, int skip_a, int skip_b,
                        Blockers& out) const;

  // Whether the segment crosses a polygon other than skip_a and skip_b, given the `count`
  // candidates of possible_blockers. The polygon hit goes first in `candidates`, for the pair's
  // next ray to try first: one of the listed, or beyond kMaxBlockers, any polygon of the tree.
  bool blocked(const glm::dvec3& from, const glm::dvec3& to, int skip_a, int skip_b,
               Blockers& candidates, int count) const;

 private:
  const PolygonBvh& bvh_;
  std::vector<Occluder> occluders_;
  double slack_ = 0.0;
};

}  // namespace radiosity
