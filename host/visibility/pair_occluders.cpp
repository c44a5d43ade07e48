// Shaft culling: the polygons that may block a segment between two convex pieces of surface.
#include "visibility/pair_occluders.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "geometry/polygon_geometry.h"

namespace radiosity {

namespace {

// Occluder tests are widened by this fraction of the scene's bounding-box diagonal: a polygon
// that comes this close to the region between two pieces is tested with rays. Far above
// rounding, and above the slack by which the BVH grows polygons past their edges.
constexpr double kShaftSlackFraction = 1e-6;

// The BVH's traversal stack bound (PolygonBvh keeps its depth below 63).
constexpr int kBoxQueryStackSize = 64;

}  // namespace

PairOccluders::PairOccluders(const std::vector<Polygon>& polygons, const PolygonBvh& bvh)
    : bvh_(bvh) {
  Box scene_box;
  for (const Polygon& p : polygons) {
    for (const glm::dvec3& v : p.vertices) scene_box.include(v);
  }
  slack_ = kShaftSlackFraction * glm::length(scene_box.upper - scene_box.lower);
  for (const Polygon& p : polygons) {
    Occluder o;
    o.normal = polygon_normal(p.vertices);
    o.offset = glm::dot(o.normal, polygon_centroid(p.vertices));
    for (const glm::dvec3& v : p.vertices) {
      o.box.include(v);
      o.thickness = std::max(o.thickness, std::abs(glm::dot(o.normal, v) - o.offset));
    }
    o.box.lower -= slack_;
    o.box.upper += slack_;
    o.thickness += slack_;
    occluders_.push_back(o);
  }
}

int PairOccluders::possible_blockers(const glm::dvec3* corners, int corner_count, int skip_a,
                                     int skip_b, Blockers& out) const {
  Box box;
  for (int k = 0; k < corner_count; ++k) box.include(corners[k]);
  const auto separates = [&](const Occluder& o) {
    int above = 0, below = 0;
    for (int k = 0; k < corner_count; ++k) {
      const double height = glm::dot(o.normal, corners[k]) - o.offset;
      above += height > o.thickness;
      below += height < -o.thickness;
    }
    return above == corner_count || below == corner_count;
  };
  const std::vector<BvhNode>& nodes = bvh_.nodes();
  const std::vector<int>& order = bvh_.primitive_order();
  int found = 0;
  std::array<int, kBoxQueryStackSize> stack;
  int depth = 0;
  if (!nodes.empty()) stack[depth++] = 0;
  while (depth > 0) {
    const int index = stack[--depth];
    const BvhNode& node = nodes[index];
    if (!box.overlaps(node.lower - slack_, node.upper + slack_)) continue;
    if (node.count == 0) {
      stack[depth++] = node.first;
      stack[depth++] = index + 1;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const int p = order[i];
      if (p == skip_a || p == skip_b) continue;
      const Occluder& o = occluders_[p];
      if (!box.overlaps(o.box.lower, o.box.upper) || separates(o)) continue;
      if (found == kMaxBlockers) return kMaxBlockers + 1;
      out[found++] = p;
    }
  }
  return found;
}

bool PairOccluders::blocked(const glm::dvec3& from, const glm::dvec3& to, int skip_a, int skip_b,
                            Blockers& candidates, int count) const {
  if (count > kMaxBlockers) {
    // Too many to test one by one: the tree, trying first the last ray's blocker (at first, a
    // possible one).
    const int blocker = bvh_.blocker(from, to, skip_a, skip_b, candidates[0]);
    if (blocker < 0) return false;
    candidates[0] = blocker;
    return true;
  }
  const int hit = bvh_.first_blocker(from, to, candidates.data(), count);
  if (hit < 0) return false;
  // Neighbouring rays tend to hit the same polygon: it goes first.
  std::swap(candidates[0], candidates[hit]);
  return true;
}

}  // namespace radiosity
