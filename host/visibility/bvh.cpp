// PolygonBvh: a surface-area-heuristic build over polygon centroids and stack-based
// any-hit/closest-hit rays.
#include "visibility/bvh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <numeric>

#include "geometry/polygon_geometry.h"

namespace radiosity {

namespace {

constexpr int kMaxLeafPolygons = 4;
// Bins per axis in which the build places the polygons' centroids to choose a split.
constexpr int kSplitBins = 12;
// Nodes above this depth split where the surface-area heuristic says; deeper ones at the median,
// which halves every range, so the depth stays below kSahDepth + log2 of any int-sized polygon
// count and the traversal stack (one entry per level, plus one) below kTraversalStackSize.
constexpr int kSahDepth = 30;
constexpr int kTraversalStackSize = 64;
// Fraction of the segment left out at each end in occluded(), so the end points' own surfaces
// and their touching neighbours do not count as blockers.
constexpr double kSegmentEndMargin = 1e-6;
// Polygons are grown past their edges by this fraction of their bounding-box diagonal, so that a
// ray through an edge shared by two polygons cannot slip between them by rounding.
constexpr double kEdgeSlackFraction = 1e-9;

glm::dvec3 vertex_mean(const std::vector<glm::dvec3>& vertices) {
  glm::dvec3 sum(0.0);
  for (const glm::dvec3& v : vertices) sum += v;
  return sum / static_cast<double>(vertices.size());
}

// Validation lets vertices leave the plane a little (measured scenes are warped).
double distance_from_mean_plane(const std::vector<glm::dvec3>& vertices) {
  const glm::dvec3 normal = polygon_normal(vertices);
  const glm::dvec3 mean = vertex_mean(vertices);
  double distance = 0.0;
  for (const glm::dvec3& v : vertices) {
    distance = std::max(distance, std::abs(glm::dot(normal, v - mean)));
  }
  return distance;
}

// Half the surface area of a box: what the heuristic weighs a child's polygons by, the chance a
// ray through the parent crosses it.
double half_surface(const glm::dvec3& lower, const glm::dvec3& upper) {
  const glm::dvec3 e = glm::max(upper - lower, glm::dvec3(0.0));
  return e.x * e.y + e.y * e.z + e.z * e.x;
}

struct Ray {
  Ray(const glm::dvec3& o, const glm::dvec3& d) : origin(o), direction(d) {
    for (int axis = 0; axis < 3; ++axis) {
      inverse_direction[axis] = d[axis] != 0.0 ? 1.0 / d[axis] : 0.0;
      enters_at_upper[axis] = d[axis] < 0.0;
    }
  }
  glm::dvec3 origin;
  glm::dvec3 direction;
  glm::dvec3 inverse_direction;  // 0 on axes the ray does not move along
  bool enters_at_upper[3];       // per axis: the ray meets a box's upper slab plane first
};

// Slab test against [t_lo, t_hi]; an axis with zero direction is a containment test, which also
// avoids the 0 * inf = NaN of the usual formula when the origin lies on a slab plane. Inline:
// the traversal's innermost step.
inline bool ray_hits_box(const Ray& ray, const BvhNode& node, double t_lo, double t_hi) {
  for (int axis = 0; axis < 3; ++axis) {
    const double o = ray.origin[axis];
    if (ray.direction[axis] == 0.0) {
      if (o < node.lower[axis] || o > node.upper[axis]) return false;
      continue;
    }
    const bool upper_first = ray.enters_at_upper[axis];
    const double t_near =
        ((upper_first ? node.upper[axis] : node.lower[axis]) - o) * ray.inverse_direction[axis];
    const double t_far =
        ((upper_first ? node.lower[axis] : node.upper[axis]) - o) * ray.inverse_direction[axis];
    t_lo = std::max(t_lo, t_near);
    t_hi = std::min(t_hi, t_far);
    if (t_lo > t_hi) return false;
  }
  return true;
}

}  // namespace

PolygonBvh::PolygonBvh(const std::vector<Polygon>& polygons) {
  const int count = static_cast<int>(polygons.size());
  std::vector<glm::dvec3> centroids(count), lowers(count), uppers(count);
  first_face_.reserve(count + 1);
  for (int p = 0; p < count; ++p) {
    const std::vector<glm::dvec3>& vertices = polygons[p].vertices;
    glm::dvec3 lower(std::numeric_limits<double>::infinity());
    glm::dvec3 upper(-std::numeric_limits<double>::infinity());
    for (const glm::dvec3& v : vertices) {
      lower = glm::min(lower, v);
      upper = glm::max(upper, v);
    }
    const double slack = kEdgeSlackFraction * glm::length(upper - lower);
    lowers[p] = lower - slack;
    uppers[p] = upper + slack;
    centroids[p] = vertex_mean(vertices);

    first_face_.push_back(static_cast<int>(faces_.size()));
    if (distance_from_mean_plane(vertices) <= slack) {
      add_face(vertices, slack);
    } else {
      for (size_t k = 1; k + 1 < vertices.size(); ++k) {
        add_face({vertices[0], vertices[k], vertices[k + 1]}, slack);
      }
    }
  }
  first_face_.push_back(static_cast<int>(faces_.size()));

  order_.resize(count);
  std::iota(order_.begin(), order_.end(), 0);
  if (count > 0) {
    nodes_.reserve(2 * count);
    build(0, count, centroids, lowers, uppers, 0);
  }
}

void PolygonBvh::add_face(const std::vector<glm::dvec3>& corners, double edge_slack) {
  Face face;
  face.normal = polygon_normal(corners);
  face.offset = glm::dot(face.normal, vertex_mean(corners));
  face.first_edge = static_cast<int>(edges_.size());
  face.edge_count = static_cast<int>(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) {
    const glm::dvec3& from = corners[i];
    const glm::dvec3& to = corners[(i + 1) % corners.size()];
    // Counter-clockwise about the normal, so normal x edge points into the polygon.
    glm::dvec3 inward = glm::cross(face.normal, to - from);
    const double length = glm::length(inward);
    if (length > 0.0) inward /= length;
    edges_.push_back({inward, glm::dot(inward, from) - edge_slack});
  }
  faces_.push_back(face);
}

int PolygonBvh::surface_area_split(int begin, int end, const glm::dvec3& centroid_lower,
                                   const glm::dvec3& centroid_upper,
                                   const std::vector<glm::dvec3>& centroids,
                                   const std::vector<glm::dvec3>& lowers,
                                   const std::vector<glm::dvec3>& uppers) {
  struct Bin {
    glm::dvec3 lower{std::numeric_limits<double>::infinity()};
    glm::dvec3 upper{-std::numeric_limits<double>::infinity()};
    int count = 0;
  };
  const auto bin_of = [&](int p, int axis) {
    const double extent = centroid_upper[axis] - centroid_lower[axis];
    const double at = (centroids[p][axis] - centroid_lower[axis]) / extent;
    const int bin = static_cast<int>(kSplitBins * at);
    return std::clamp(bin, 0, kSplitBins - 1);
  };
  // The split between bins that minimises the polygons of each side times its box's surface.
  double best_cost = std::numeric_limits<double>::infinity();
  int best_axis = -1, best_split = 0;
  for (int axis = 0; axis < 3; ++axis) {
    if (!(centroid_upper[axis] > centroid_lower[axis])) continue;
    std::array<Bin, kSplitBins> bins;
    for (int i = begin; i < end; ++i) {
      const int p = order_[i];
      Bin& bin = bins[bin_of(p, axis)];
      bin.lower = glm::min(bin.lower, lowers[p]);
      bin.upper = glm::max(bin.upper, uppers[p]);
      ++bin.count;
    }
    // right_cost[k]: bins k and above, as one box.
    std::array<double, kSplitBins> right_cost{};
    Bin right;
    for (int k = kSplitBins - 1; k > 0; --k) {
      right.lower = glm::min(right.lower, bins[k].lower);
      right.upper = glm::max(right.upper, bins[k].upper);
      right.count += bins[k].count;
      right_cost[k] = right.count > 0 ? right.count * half_surface(right.lower, right.upper) : 0.0;
    }
    Bin left;
    for (int k = 1; k < kSplitBins; ++k) {
      left.lower = glm::min(left.lower, bins[k - 1].lower);
      left.upper = glm::max(left.upper, bins[k - 1].upper);
      left.count += bins[k - 1].count;
      if (left.count == 0 || left.count == end - begin) continue;
      const double cost = left.count * half_surface(left.lower, left.upper) + right_cost[k];
      if (cost < best_cost) {
        best_cost = cost;
        best_axis = axis;
        best_split = k;
      }
    }
  }
  if (best_axis < 0) return begin;
  const auto middle = std::partition(order_.begin() + begin, order_.begin() + end,
                                     [&](int p) { return bin_of(p, best_axis) < best_split; });
  return static_cast<int>(middle - order_.begin());
}

int PolygonBvh::build(int begin, int end, const std::vector<glm::dvec3>& centroids,
                      const std::vector<glm::dvec3>& lowers,
                      const std::vector<glm::dvec3>& uppers, int depth) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  BvhNode node;
  node.lower = glm::dvec3(std::numeric_limits<double>::infinity());
  node.upper = glm::dvec3(-std::numeric_limits<double>::infinity());
  glm::dvec3 centroid_lower = node.lower;
  glm::dvec3 centroid_upper = node.upper;
  for (int i = begin; i < end; ++i) {
    const int p = order_[i];
    node.lower = glm::min(node.lower, lowers[p]);
    node.upper = glm::max(node.upper, uppers[p]);
    centroid_lower = glm::min(centroid_lower, centroids[p]);
    centroid_upper = glm::max(centroid_upper, centroids[p]);
  }

  if (end - begin <= kMaxLeafPolygons) {
    node.first = begin;
    node.count = end - begin;
    nodes_[index] = node;
    return index;
  }

  int middle = depth < kSahDepth ? surface_area_split(begin, end, centroid_lower, centroid_upper,
                                                       centroids, lowers, uppers)
                                  : begin;
  if (middle == begin) {
    const glm::dvec3 extent = centroid_upper - centroid_lower;
    const int axis =
        extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    middle = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end,
                     [&](int a, int b) { return centroids[a][axis] < centroids[b][axis]; });
  }
  build(begin, middle, centroids, lowers, uppers, depth + 1);
  node.first = build(middle, end, centroids, lowers, uppers, depth + 1);
  node.count = 0;
  nodes_[index] = node;
  return index;
}

std::optional<double> PolygonBvh::intersect(int p, const glm::dvec3& origin,
                                            const glm::dvec3& direction, double t_lo,
                                            double t_hi) const {
  std::optional<double> nearest;
  for (int f = first_face_[p]; f < first_face_[p + 1]; ++f) {
    const Face& face = faces_[f];
    const double approach = glm::dot(face.normal, direction);
    if (approach == 0.0) continue;  // parallel to the plane (or a degenerate face)
    const double t = (face.offset - glm::dot(face.normal, origin)) / approach;
    if (t < t_lo || t > t_hi || (nearest && t >= *nearest)) continue;
    const glm::dvec3 point = origin + t * direction;
    bool inside = true;
    for (int e = face.first_edge; inside && e < face.first_edge + face.edge_count; ++e) {
      inside = glm::dot(edges_[e].inward, point) >= edges_[e].offset;
    }
    if (inside) nearest = t;
  }
  return nearest;
}

int PolygonBvh::blocker(const glm::dvec3& a, const glm::dvec3& b, int skip_a, int skip_b,
                        int hint) const {
  if (nodes_.empty()) return -1;
  const Ray ray(a, b - a);
  const double t_lo = kSegmentEndMargin;
  const double t_hi = 1.0 - kSegmentEndMargin;
  if (hint == skip_a || hint == skip_b) hint = -1;
  if (hint >= 0 && intersect(hint, ray.origin, ray.direction, t_lo, t_hi)) return hint;
  if (!ray_hits_box(ray, nodes_[0], t_lo, t_hi)) return -1;
  // The nodes on the stack are those whose boxes the segment meets: a child is tested before
  // it is pushed.
  std::array<int, kTraversalStackSize> stack;
  int depth = 0;
  stack[depth++] = 0;
  while (depth > 0) {
    const int index = stack[--depth];
    const BvhNode& node = nodes_[index];
    if (node.count == 0) {
      if (ray_hits_box(ray, nodes_[node.first], t_lo, t_hi)) stack[depth++] = node.first;
      if (ray_hits_box(ray, nodes_[index + 1], t_lo, t_hi)) stack[depth++] = index + 1;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const int p = order_[i];
      if (p == skip_a || p == skip_b || p == hint) continue;
      if (intersect(p, ray.origin, ray.direction, t_lo, t_hi)) return p;
    }
  }
  return -1;
}

int PolygonBvh::first_blocker(const glm::dvec3& a, const glm::dvec3& b, const int* polygons,
                              int count) const {
  const glm::dvec3 direction = b - a;
  for (int i = 0; i < count; ++i) {
    if (intersect(polygons[i], a, direction, kSegmentEndMargin, 1.0 - kSegmentEndMargin)) {
      return i;
    }
  }
  return -1;
}

PolygonBvh::Hit PolygonBvh::closest(const glm::dvec3& origin, const glm::dvec3& direction,
                                    double t_min, double t_max, int skip) const {
  Hit hit;
  if (nodes_.empty()) return hit;
  const Ray ray(origin, direction);
  double t_best = t_max;
  std::array<int, kTraversalStackSize> stack;
  int depth = 0;
  stack[depth++] = 0;
  while (depth > 0) {
    const int index = stack[--depth];
    const BvhNode& node = nodes_[index];
    // Rechecked on pop: the box may have been pushed before a nearer hit shrank t_best.
    if (!ray_hits_box(ray, node, t_min, t_best)) continue;
    if (node.count == 0) {
      int near = index + 1;
      int far = node.first;
      // Visiting the child whose centre lies first along the ray finds near hits early, and the
      // shrunken t_best then prunes the other.
      if (glm::dot(nodes_[far].lower + nodes_[far].upper - nodes_[near].lower - nodes_[near].upper,
                   direction) < 0.0) {
        std::swap(near, far);
      }
      stack[depth++] = far;
      stack[depth++] = near;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const int p = order_[i];
      if (p == skip) continue;
      const std::optional<double> t = intersect(p, ray.origin, ray.direction, t_min, t_best);
      if (t && *t > t_min && *t < t_best) {
        t_best = *t;
        hit.polygon = p;
        hit.t = *t;
      }
    }
  }
  return hit;
}

}  // namespace radiosity
