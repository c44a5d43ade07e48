// PolygonBvh against every polygon tested one by one: the same occlusion for any segment, the
// nearest hit, and a depth its traversal stack holds whatever the polygons' layout.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <glm/geometric.hpp>
#include <numeric>
#include <random>
#include <vector>

#include "visibility/bvh.h"

namespace radiosity {
namespace {

// Uniform numbers from mt19937's exactly specified output.
class Uniform {
 public:
  explicit Uniform(uint32_t seed) : engine_(seed) {}
  double operator()(double low, double high) {
    return low + (high - low) * (static_cast<double>(engine_() >> 8) * (1.0 / 16777216.0));
  }
  glm::dvec3 point(double low, double high) {
    return {(*this)(low, high), (*this)(low, high), (*this)(low, high)};
  }

 private:
  std::mt19937 engine_;
};

// Small triangles and quads scattered in a unit box, inside six large walls (the mix of a
// furnished room: the walls' boxes overlap everything).
std::vector<Polygon> room_of_clutter(uint32_t seed, int count) {
  Uniform uniform(seed);
  std::vector<Polygon> polygons;
  const double w = 1.5;
  const glm::dvec3 c[8] = {{-w, -w, -w}, {w, -w, -w}, {w, w, -w}, {-w, w, -w},
                           {-w, -w, w},  {w, -w, w},  {w, w, w},  {-w, w, w}};
  for (const auto& face : {std::array<int, 4>{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                           {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 5, 6, 2}}) {
    polygons.push_back({{c[face[0]], c[face[1]], c[face[2]], c[face[3]]}});
  }
  for (int i = 0; i < count; ++i) {
    const glm::dvec3 at = uniform.point(-1.0, 1.0);
    const glm::dvec3 u = uniform.point(-0.08, 0.08), v = uniform.point(-0.08, 0.08);
    if (i % 3 == 0) {
      polygons.push_back({{at, at + u, at + u + v, at + v}});
    } else {
      polygons.push_back({{at, at + u, at + v}});
    }
  }
  return polygons;
}

std::vector<int> all_but(int count, int skip_a, int skip_b) {
  std::vector<int> ids;
  for (int p = 0; p < count; ++p) {
    if (p != skip_a && p != skip_b) ids.push_back(p);
  }
  return ids;
}

TEST(PolygonBvh, OccludesExactlyAsEveryPolygonTestedAlone) {
  const std::vector<Polygon> polygons = room_of_clutter(11, 3000);
  const PolygonBvh bvh(polygons);
  const int n = static_cast<int>(polygons.size());
  Uniform uniform(12);
  int blocked = 0;
  for (int k = 0; k < 4000; ++k) {
    const glm::dvec3 a = uniform.point(-1.4, 1.4), b = uniform.point(-1.4, 1.4);
    const int skip_a = k % 7 == 0 ? -1 : static_cast<int>(uniform(0, n));
    const int skip_b = k % 5 == 0 ? -1 : static_cast<int>(uniform(0, n));
    const std::vector<int> others = all_but(n, skip_a, skip_b);
    const bool expected =
        bvh.first_blocker(a, b, others.data(), static_cast<int>(others.size())) >= 0;
    ASSERT_EQ(bvh.occluded(a, b, skip_a, skip_b), expected) << "segment " << k;
    blocked += expected;
  }
  // Both answers are common, so neither is given by default.
  EXPECT_GT(blocked, 400);
  EXPECT_LT(blocked, 3600);
}

// A ray of a pair tries the last ray's blocker first: the answer is the same whether the hint
// blocks this ray or not, and the polygon named blocks it.
TEST(PolygonBvh, ABlockerHintChangesNoAnswer) {
  const std::vector<Polygon> polygons = room_of_clutter(13, 3000);
  const PolygonBvh bvh(polygons);
  const int n = static_cast<int>(polygons.size());
  Uniform uniform(14);
  int hint = -1, hints_that_blocked = 0;
  glm::dvec3 a(0.0), b(0.0);
  int skip_a = -1, skip_b = -1;
  for (int k = 0; k < 4000; ++k) {
    // Four nearby segments at a time, as a link's rays are, so that hints often block.
    if (k % 4 == 0) {
      a = uniform.point(-1.4, 1.4);
      b = uniform.point(-1.4, 1.4);
      skip_a = static_cast<int>(uniform(0, n));
      skip_b = static_cast<int>(uniform(0, n));
    } else {
      a += uniform.point(-0.01, 0.01);
      b += uniform.point(-0.01, 0.01);
    }
    const int usable_hint = hint == skip_a || hint == skip_b ? -1 : hint;
    const int found = bvh.blocker(a, b, skip_a, skip_b, usable_hint);
    ASSERT_EQ(found >= 0, bvh.occluded(a, b, skip_a, skip_b)) << "segment " << k;
    if (found < 0) continue;
    ASSERT_NE(found, skip_a);
    ASSERT_NE(found, skip_b);
    ASSERT_EQ(bvh.first_blocker(a, b, &found, 1), 0) << "segment " << k;
    hints_that_blocked += found == usable_hint;
    hint = found;
  }
  EXPECT_GT(hints_that_blocked, 0);
}

TEST(PolygonBvh, FindsTheNearestHit) {
  const std::vector<Polygon> polygons = room_of_clutter(21, 2000);
  const PolygonBvh bvh(polygons);
  const int n = static_cast<int>(polygons.size());
  Uniform uniform(22);
  for (int k = 0; k < 2000; ++k) {
    const glm::dvec3 origin = uniform.point(-1.2, 1.2);
    const glm::dvec3 direction = glm::normalize(uniform.point(-1.0, 1.0));
    const int skip = k % 3 == 0 ? -1 : static_cast<int>(uniform(0, n));
    const PolygonBvh::Hit hit = bvh.closest(origin, direction, 1e-9, 10.0, skip);
    // Every ray ends on a wall at the latest.
    ASSERT_GE(hit.polygon, 0) << "ray " << k;
    ASSERT_NE(hit.polygon, skip);
    const std::vector<int> others = all_but(n, skip, -1);
    const glm::dvec3 before = origin + 0.999 * hit.t * direction;
    const glm::dvec3 beyond = origin + 1.001 * hit.t * direction;
    EXPECT_LT(bvh.first_blocker(origin, before, others.data(), static_cast<int>(others.size())), 0)
        << "ray " << k << ": a polygon lies before the nearest hit";
    EXPECT_GE(bvh.first_blocker(origin, beyond, &hit.polygon, 1), 0)
        << "ray " << k << ": the hit polygon is not crossed at its t";
  }
}

// Depth of the flat tree: a node's left child follows it, `first` names its right child.
int depth_below(const std::vector<BvhNode>& nodes, int node) {
  if (nodes[node].count > 0) return 0;
  return 1 + std::max(depth_below(nodes, node + 1), depth_below(nodes, nodes[node].first));
}

// Polygons at distances that grow by half at each (each split of the heuristic peels off the
// farthest few), and many at one centroid (no split parts them): the tree stays shallow enough for
// the traversal stack of 64 entries (host and kernels), and its rays still find every blocker.
TEST(PolygonBvh, StaysWithinTheTraversalStackOnSkewedLayouts) {
  std::vector<Polygon> polygons;
  for (int i = 0; i < 600; ++i) {
    const double x = std::pow(1.5, i);
    polygons.push_back({{{x, -1, -1}, {x, 1, -1}, {x, 1, 1}, {x, -1, 1}}});
  }
  for (int i = 0; i < 300; ++i) {
    const double s = 0.5 + 0.001 * i;
    polygons.push_back({{{-2, -s, -s}, {-2, s, -s}, {-2, s, s}, {-2, -s, s}}});
  }
  const PolygonBvh bvh(polygons);
  EXPECT_LT(depth_below(bvh.nodes(), 0), 63);
  const int n = static_cast<int>(polygons.size());
  Uniform uniform(31);
  for (int k = 0; k < 300; ++k) {
    const glm::dvec3 a(uniform(-3.0, 1.0e6), uniform(-0.5, 0.5), uniform(-0.5, 0.5));
    const glm::dvec3 b(uniform(-3.0, 1.0e6), uniform(-0.5, 0.5), uniform(-0.5, 0.5));
    const std::vector<int> everything = all_but(n, -1, -1);
    ASSERT_EQ(bvh.occluded(a, b, -1, -1),
              bvh.first_blocker(a, b, everything.data(), n) >= 0)
        << "segment " << k;
  }
}

}  // namespace
}  // namespace radiosity
