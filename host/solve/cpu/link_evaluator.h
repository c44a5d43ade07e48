// Form factors and visibility of the links of one hierarchy, for the CPU hierarchical solver.
#pragma once

#include <array>
#include <glm/common.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <vector>

#include "mesh/hierarchy.h"
#include "scene/scene.h"
#include "solve/settings.h"
#include "visibility/bvh.h"

namespace radiosity {

// Rays of a link are tested against its culled candidate occluders when they are at most this
// many, and through the whole BVH otherwise.
constexpr int kMaxBlockers = 32;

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

// Form factors and visibility of links between the nodes of one hierarchy.
class LinkEvaluator {
 public:
  LinkEvaluator(const Scene& scene, const Hierarchy& hierarchy, const PolygonBvh* bvh,
                const SolveSettings& settings);

  // F from receiver to sender, unoccluded (hr_link_form_factor).
  double form_factor(int receiver, int sender) const;

  // The unblocked fraction of the rays between stratified points of nodes a and b that count
  // (hr_ray_counts; all of them when none does), the same for (a, b) and (b, a): side 0 of the
  // pair is the lower id, the seed the unordered pair of ids.
  float visibility(int a, int b) const;

 private:
  // Whether the segment crosses a polygon other than those of nodes a and b, given the
  // `count` candidates of possible_blockers (which it reorders).
  bool blocked(const glm::dvec3& from, const glm::dvec3& to, int a, int b,
               std::array<int, kMaxBlockers>& candidates, int count) const;

  // Lists in `out` the polygons other than the two nodes' own that may cross a segment between
  // them, and returns their number (above kMaxBlockers: too many to list, test them all). Such
  // a segment lies in the convex hull of the nodes' corners, so a polygon cannot cross it when
  // it misses the hull's bounding box or when its plane has every corner on one side. Exact in
  // that direction: rays find nothing in the polygons left out.
  int possible_blockers(int a, int b, std::array<int, kMaxBlockers>& out) const;

  const Hierarchy& h_;
  const PolygonBvh* bvh_;
  int kind_;
  int samples_;
  int rays_;
  std::vector<Occluder> occluders_;
  double slack_ = 0.0;
};

}  // namespace radiosity
