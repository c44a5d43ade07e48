// Coplanar overlapping input polygons (see the header).
#include "solve/coplanar_overlap.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <vector>

#include "geometry/polygon_geometry.h"
#include "visibility/bvh.h"

namespace radiosity {

namespace {

struct Plane {
  glm::dvec3 normal{0.0};
  double offset = 0.0;  // dot(normal, x) on the plane
  double area = 0.0;
  glm::dvec3 lower{0.0}, upper{0.0};
};

Plane plane_of(const Polygon& p) {
  Plane plane;
  plane.normal = polygon_normal(p.vertices);
  plane.offset = glm::dot(plane.normal, p.vertices[0]);
  plane.area = polygon_area(p.vertices);
  plane.lower = plane.upper = p.vertices[0];
  for (const glm::dvec3& v : p.vertices) {
    plane.lower = glm::min(plane.lower, v);
    plane.upper = glm::max(plane.upper, v);
  }
  return plane;
}

using Point = glm::dvec2;

double cross(const Point& a, const Point& b) { return a.x * b.y - a.y * b.x; }

double area_2d(const std::vector<Point>& v) {
  double twice = 0.0;
  for (size_t k = 0; k < v.size(); ++k) twice += cross(v[k], v[(k + 1) % v.size()]);
  return 0.5 * std::abs(twice);
}

// The area that convex polygon `clip` (counter-clockwise) shares with `subject`, by clipping
// the subject against each of its edges (Sutherland-Hodgman).
double shared_area(const std::vector<Point>& clip, std::vector<Point> subject) {
  for (size_t k = 0; k < clip.size() && !subject.empty(); ++k) {
    const Point a = clip[k], edge = clip[(k + 1) % clip.size()] - a;
    const auto inside = [&](const Point& x) { return cross(edge, x - a); };
    std::vector<Point> kept;
    for (size_t i = 0; i < subject.size(); ++i) {
      const Point& from = subject[i];
      const Point& to = subject[(i + 1) % subject.size()];
      const double s_from = inside(from), s_to = inside(to);
      if (s_from >= 0.0) kept.push_back(from);
      if ((s_from >= 0.0) != (s_to >= 0.0)) {
        kept.push_back(from + (to - from) * (s_from / (s_from - s_to)));
      }
    }
    subject = std::move(kept);
  }
  return subject.size() < 3 ? 0.0 : area_2d(subject);
}

// Whether polygons a and b lie in one plane, face the same way and share a positive area.
bool overlap(const Scene& scene, const std::vector<Plane>& planes, int a, int b) {
  const Plane& pa = planes[a];
  const Plane& pb = planes[b];
  if (glm::dot(pa.normal, pb.normal) < 1.0 - kCoplanarTolerance) return false;
  const double tolerance = kCoplanarTolerance * std::sqrt(std::max(pa.area, pb.area));
  for (const glm::dvec3& v : scene.polygons[b].vertices) {
    if (std::abs(glm::dot(pa.normal, v) - pa.offset) > tolerance) return false;
  }
  // Both in a's plane, in a frame (u, v) whose u x v is a's normal: counter-clockwise stays so.
  const glm::dvec3 u =
      glm::normalize(scene.polygons[a].vertices[1] - scene.polygons[a].vertices[0]);
  const glm::dvec3 v = glm::cross(pa.normal, u);
  const glm::dvec3 origin = scene.polygons[a].vertices[0];
  const auto flat = [&](const Polygon& p) {
    std::vector<Point> points;
    for (const glm::dvec3& x : p.vertices)
      points.emplace_back(glm::dot(x - origin, u), glm::dot(x - origin, v));
    return points;
  };
  const double shared = shared_area(flat(scene.polygons[a]), flat(scene.polygons[b]));
  return shared > kOverlapAreaFraction * std::min(pa.area, pb.area);
}

bool boxes_touch(const glm::dvec3& lower_a, const glm::dvec3& upper_a, const glm::dvec3& lower_b,
                 const glm::dvec3& upper_b) {
  for (int axis = 0; axis < 3; ++axis) {
    if (upper_a[axis] < lower_b[axis] || upper_b[axis] < lower_a[axis]) return false;
  }
  return true;
}

}  // namespace

CoplanarOverlaps find_coplanar_overlaps(const Scene& scene) {
  CoplanarOverlaps found;
  if (scene.polygons.size() < 2) return found;
  std::vector<Plane> planes;
  for (const Polygon& p : scene.polygons) planes.push_back(plane_of(p));
  const PolygonBvh bvh(scene.polygons);
  const std::vector<BvhNode>& nodes = bvh.nodes();
  std::vector<int> stack;
  for (int a = 0; a < static_cast<int>(planes.size()); ++a) {
    const double margin = kCoplanarTolerance * std::sqrt(planes[a].area);
    const glm::dvec3 lower = planes[a].lower - margin, upper = planes[a].upper + margin;
    stack.assign(1, 0);
    while (!stack.empty()) {
      const BvhNode& node = nodes[stack.back()];
      const int index = stack.back();
      stack.pop_back();
      if (!boxes_touch(lower, upper, node.lower, node.upper)) continue;
      if (node.count == 0) {
        stack.push_back(index + 1);  // the left child follows its parent
        stack.push_back(node.first);
        continue;
      }
      for (int k = node.first; k < node.first + node.count; ++k) {
        const int b = bvh.primitive_order()[k];
        if (b <= a || !overlap(scene, planes, a, b)) continue;
        if (found.pairs++ == 0) {
          found.first = a;
          found.second = b;
        }
      }
    }
  }
  return found;
}

std::optional<std::string> coplanar_overlap_warning(const Scene& scene) {
  const CoplanarOverlaps found = find_coplanar_overlaps(scene);
  if (found.pairs == 0) return std::nullopt;
  const auto name = [&](int p) {
    const int line = scene.polygons[p].source_line;
    return "surface " + std::to_string(p) + (line > 0 ? " at line " + std::to_string(line) : "");
  };
  return scene.source + ": " + std::to_string(found.pairs) +
         (found.pairs == 1 ? " pair" : " pairs") +
         " of coplanar polygons overlap, so their light counts twice (the first: " +
         name(found.first) + " and " + name(found.second) +
         "); remove the duplicates or move a decal off its wall";
}

}  // namespace radiosity
