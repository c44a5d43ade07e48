// Triangulating a concave or non-planar polygon by ear clipping in its best-fit plane.
#include "scene/ear_clipping.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "geometry/polygon_geometry.h"

namespace radiosity {

namespace {

double orientation(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// The polygon in coordinates of its best-fit plane, counter-clockwise.
std::vector<glm::dvec2> in_plane(const std::vector<glm::dvec3>& polygon) {
  const glm::dvec3 normal = polygon_normal(polygon);
  const glm::dvec3 helper =
      std::abs(normal.x) < 0.6 ? glm::dvec3(1.0, 0.0, 0.0) : glm::dvec3(0.0, 1.0, 0.0);
  const glm::dvec3 u = glm::normalize(glm::cross(helper, normal));
  const glm::dvec3 v = glm::cross(normal, u);
  std::vector<glm::dvec2> points;
  points.reserve(polygon.size());
  for (const glm::dvec3& p : polygon)
    points.emplace_back(glm::dot(p - polygon[0], u), glm::dot(p - polygon[0], v));
  return points;
}

}  // namespace

std::vector<std::array<int, 3>> ear_clipped(const std::vector<glm::dvec3>& polygon) {
  const std::vector<glm::dvec2> p = in_plane(polygon);
  const int n = static_cast<int>(p.size());
  glm::dvec2 low = p[0], high = p[0];
  for (const glm::dvec2& q : p) {
    low = glm::min(low, q);
    high = glm::max(high, q);
  }
  // Twice a triangle's area below this is zero: rounding, not geometry.
  const double zero = 1e-12 * glm::dot(high - low, high - low);

  std::vector<int> prev(n), next(n);
  for (int i = 0; i < n; ++i) {
    prev[i] = (i + n - 1) % n;
    next[i] = (i + 1) % n;
  }
  // A corner is an ear when it turns left and no other corner lies inside its triangle or on
  // its edges (a reflex corner on the cut would leave the rest touching itself); corners at
  // the same place as the triangle's own (a keyhole's doubled edge) do not count.
  const auto is_ear = [&](int b) {
    const int a = prev[b], c = next[b];
    for (int j = next[c]; j != a; j = next[j]) {
      if (p[j] == p[a] || p[j] == p[b] || p[j] == p[c]) continue;
      if (orientation(p[a], p[b], p[j]) >= -zero && orientation(p[b], p[c], p[j]) >= -zero &&
          orientation(p[c], p[a], p[j]) >= -zero) {
        return false;
      }
    }
    return true;
  };

  std::vector<std::array<int, 3>> triangles;
  // Wound as the polygon is, even where a self-crossing polygon turns the other way.
  const auto add_triangle = [&](int a, int b, int c) {
    const double turn = orientation(p[a], p[b], p[c]);
    if (std::abs(turn) <= zero) return;
    triangles.push_back(turn > 0.0 ? std::array<int, 3>{a, b, c} : std::array<int, 3>{c, b, a});
  };
  int remaining = n;
  int corner = 0;
  int tried = 0;  // corners tried since the last one was clipped
  const auto clip = [&](int b, bool keep) {
    if (keep) add_triangle(prev[b], b, next[b]);
    next[prev[b]] = next[b];
    prev[next[b]] = prev[b];
    --remaining;
    corner = prev[b];
    tried = 0;
  };
  while (remaining > 3) {
    const double turn = orientation(p[prev[corner]], p[corner], p[next[corner]]);
    if (std::abs(turn) <= zero) {
      clip(corner, false);  // in line with its neighbours: no area to keep
    } else if (turn > 0.0 && is_ear(corner)) {
      clip(corner, true);
    } else if (++tried > remaining) {
      // No ear anywhere: the polygon crosses itself. Clip its most convex corner.
      int best = corner;
      for (int j = next[corner]; j != corner; j = next[j]) {
        if (orientation(p[prev[j]], p[j], p[next[j]]) >
            orientation(p[prev[best]], p[best], p[next[best]])) {
          best = j;
        }
      }
      clip(best, true);
    } else {
      corner = next[corner];
    }
  }
  add_triangle(prev[corner], corner, next[corner]);
  return triangles;
}

}  // namespace radiosity
