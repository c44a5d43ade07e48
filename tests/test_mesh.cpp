// Tests of the mesh builder: edge lengths, areas, element attributes, counts and point_on.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "geometry/polygon_geometry.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "util/input_error.h"
#include "util/numbers.h"

namespace radiosity {
namespace {

Scene scene_of(const std::vector<std::vector<glm::dvec3>>& polygons) {
  Scene scene;
  scene.materials.push_back(Material{"grey", glm::dvec3(0.5), glm::dvec3(0.0)});
  for (const std::vector<glm::dvec3>& vertices : polygons) {
    Polygon p;
    p.vertices = vertices;
    scene.polygons.push_back(p);
  }
  return scene;
}

// A regular n-gon of circumradius r in a tilted plane, counter-clockwise about its normal.
std::vector<glm::dvec3> regular_polygon(int n, double r) {
  const glm::dvec3 u = glm::normalize(glm::dvec3(1, 0, 1)), v(0, 1, 0);
  std::vector<glm::dvec3> corners;
  for (int k = 0; k < n; ++k) {
    const double angle = 2 * kPi * k / n + 0.3;
    corners.push_back(glm::dvec3(0.5, -1, 2) + r * (std::cos(angle) * u + std::sin(angle) * v));
  }
  return corners;
}

// One polygon of each kind the builder handles differently: a triangle, a quad that is no
// parallelogram, a regular hexagon and an irregular pentagon.
std::vector<std::vector<glm::dvec3>> assorted_polygons() {
  return {{{0, 0, 0}, {1.3, 0, 0}, {0.2, 0.9, 0}},
          {{0, 0, 1}, {2, 0, 1}, {1.5, 1, 1.5}, {0.25, 1, 1.5}},
          regular_polygon(6, 1.0),
          {{0, 3, 0}, {2, 3, 0}, {2.5, 3, 1}, {1, 3, 2.2}, {-0.4, 3, 1}}};
}

std::vector<glm::dvec3> corners_of(const Mesh& mesh, const Element& e) {
  std::vector<glm::dvec3> corners;
  for (int k = 0; k < e.corner_count; ++k) corners.push_back(mesh.corner(e, k));
  return corners;
}

// True when p lies in the plane of the convex polygon and inside or on its boundary.
bool inside_convex(const glm::dvec3& p, const std::vector<glm::dvec3>& polygon, double tolerance) {
  const glm::dvec3 normal = polygon_normal(polygon);
  if (std::abs(glm::dot(normal, p - polygon[0])) > tolerance) return false;
  for (size_t k = 0; k < polygon.size(); ++k) {
    const glm::dvec3 edge = polygon[(k + 1) % polygon.size()] - polygon[k];
    const glm::dvec3 inward = glm::normalize(glm::cross(normal, edge));
    if (glm::dot(inward, p - polygon[k]) < -tolerance) return false;
  }
  return true;
}

TEST(MeshBuild, NoElementEdgeLongerThanMaxEdge) {
  const Scene scene = scene_of(assorted_polygons());
  for (const double max_edge : {2.0, 0.5, 0.3, 0.07}) {
    const Mesh mesh = build_mesh(scene, max_edge);
    std::vector<int> per_surface(scene.polygons.size(), 0);
    for (const Element& e : mesh.elements) {
      ++per_surface[e.surface];
      for (int k = 0; k < e.corner_count; ++k) {
        const double edge =
            glm::length(mesh.corner(e, (k + 1) % e.corner_count) - mesh.corner(e, k));
        ASSERT_LE(edge, max_edge * (1 + 1e-12))
            << "surface " << e.surface << " max edge " << max_edge;
      }
    }
    for (size_t s = 0; s < per_surface.size(); ++s) EXPECT_GT(per_surface[s], 0) << "surface " << s;
  }
}

TEST(MeshBuild, ElementAreasSumToThePolygonArea) {
  const Scene scene = scene_of(assorted_polygons());
  for (const double max_edge : {10.0, 0.4, 0.11}) {
    const Mesh mesh = build_mesh(scene, max_edge);
    std::vector<double> area(scene.polygons.size(), 0.0);
    for (const Element& e : mesh.elements) {
      area[e.surface] += e.area;
      EXPECT_NEAR(e.area, polygon_area(corners_of(mesh, e)), 1e-14);
    }
    for (size_t s = 0; s < scene.polygons.size(); ++s) {
      const double expected = polygon_area(scene.polygons[s].vertices);
      EXPECT_NEAR(area[s], expected, 1e-12 * expected)
          << "surface " << s << " max edge " << max_edge;
    }
  }
}

TEST(MeshBuild, ElementsKeepTheirPolygonsIndexAndNormal) {
  const Scene scene = scene_of(assorted_polygons());
  const Mesh mesh = build_mesh(scene, 0.25);
  int previous_surface = 0;
  for (const Element& e : mesh.elements) {
    ASSERT_GE(e.surface, 0);
    ASSERT_LT(e.surface, static_cast<int>(scene.polygons.size()));
    // Polygon by polygon, in input order.
    EXPECT_GE(e.surface, previous_surface);
    previous_surface = e.surface;
    const std::vector<glm::dvec3>& polygon = scene.polygons[e.surface].vertices;
    const std::vector<glm::dvec3> corners = corners_of(mesh, e);
    for (const glm::dvec3& c : corners) {
      EXPECT_TRUE(inside_convex(c, polygon, 1e-12)) << "a corner outside surface " << e.surface;
    }
    EXPECT_TRUE(inside_convex(e.centroid, corners, 1e-12)) << "surface " << e.surface;
    const glm::dvec3 expected_normal = polygon_normal(polygon);
    EXPECT_NEAR(glm::length(e.normal - expected_normal), 0.0, 1e-15) << "surface " << e.surface;
    // Wound counter-clockwise about that normal.
    EXPECT_NEAR(glm::length(polygon_normal(corners) - expected_normal), 0.0, 1e-12)
        << "surface " << e.surface;
  }
  EXPECT_EQ(previous_surface, static_cast<int>(scene.polygons.size()) - 1);
}

TEST(MeshBuild, CountsForSimplePolygons) {
  // A 2 x 1 rectangle with max edge 0.5: a 4 x 2 grid of 0.5 x 0.5 squares.
  const Mesh rectangle = build_mesh(scene_of({{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}}), 0.5);
  ASSERT_EQ(rectangle.elements.size(), 8u);
  for (const Element& e : rectangle.elements) {
    EXPECT_EQ(e.corner_count, 4);
    EXPECT_NEAR(e.area, 0.25, 1e-15);
  }
  // Its elements share the grid's (4 + 1) x (2 + 1) vertices.
  EXPECT_EQ(rectangle.vertices.size(), 15u);

  // A right triangle with unit legs: the hypotenuse sqrt(2) needs 3 divisions, 3^2 triangles.
  const Mesh triangle = build_mesh(scene_of({{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}), 0.5);
  EXPECT_EQ(triangle.elements.size(), 9u);
  for (const Element& e : triangle.elements) EXPECT_EQ(e.corner_count, 3);

  // A regular hexagon of circumradius 1: its fan of 4 triangles has the diameter 2 as its
  // longest edge, so each triangle is cut 4 times along each side, 4 x 4^2 elements.
  const Mesh hexagon = build_mesh(scene_of({regular_polygon(6, 1.0)}), 0.5);
  EXPECT_EQ(hexagon.elements.size(), 64u);

  // An edge exactly a whole number of max edges long is not cut once more.
  EXPECT_EQ(build_mesh(scene_of({{{0, 0, 0}, {0.3, 0, 0}, {0.3, 0.1, 0}, {0, 0.1, 0}}}), 0.1)
                .elements.size(),
            3u);
}

// Every interior element edge is an edge of exactly one other element of the same polygon (by
// position): no T-junctions, also across the fan diagonals of an n-gon.
TEST(MeshBuild, ElementsMeetEdgeToEdge) {
  const Scene scene = scene_of(assorted_polygons());
  const Mesh mesh = build_mesh(scene, 0.3);
  const auto same = [](const glm::dvec3& a, const glm::dvec3& b) {
    return glm::length(a - b) < 1e-12;
  };
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    for (int k = 0; k < e.corner_count; ++k) {
      const glm::dvec3 a = mesh.corner(e, k), b = mesh.corner(e, (k + 1) % e.corner_count);
      int matches = 0;
      for (size_t j = 0; j < mesh.elements.size(); ++j) {
        const Element& other = mesh.elements[j];
        if (j == i || other.surface != e.surface) continue;
        for (int m = 0; m < other.corner_count; ++m) {
          const glm::dvec3 c = mesh.corner(other, m);
          const glm::dvec3 d = mesh.corner(other, (m + 1) % other.corner_count);
          matches += same(a, d) && same(b, c);  // a neighbour runs the other way
        }
      }
      // On the polygon's boundary the edge has no neighbour.
      const std::vector<glm::dvec3>& polygon = scene.polygons[e.surface].vertices;
      bool on_boundary = false;
      for (size_t s = 0; s < polygon.size(); ++s) {
        const glm::dvec3 p = polygon[s], q = polygon[(s + 1) % polygon.size()];
        const auto on_side = [&](const glm::dvec3& x) {
          return glm::length(glm::cross(q - p, x - p)) < 1e-12 * glm::length(q - p) &&
                 glm::dot(x - p, q - p) >= -1e-12 && glm::dot(x - q, p - q) >= -1e-12;
        };
        on_boundary |= on_side(a) && on_side(b);
      }
      EXPECT_EQ(matches, on_boundary ? 0 : 1)
          << "surface " << e.surface << " element " << i << " edge " << k;
    }
  }
}

TEST(MeshPointOn, StaysInsideTheElement) {
  const Mesh mesh = build_mesh(scene_of(assorted_polygons()), 0.6);
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Element& e : mesh.elements) {
    const std::vector<glm::dvec3> corners = corners_of(mesh, e);
    for (int trial = 0; trial < 50; ++trial) {
      const double u = unit(random), v = unit(random);
      const glm::dvec3 p = mesh.point_on(e, u, v);
      ASSERT_TRUE(inside_convex(p, corners, 1e-12))
          << "surface " << e.surface << " corners " << e.corner_count << " u " << u << " v " << v;
    }
    // The corners of the parameter square land on the element's corners.
    EXPECT_NEAR(glm::length(mesh.point_on(e, 0, 0) - corners[0]), 0.0, 1e-15);
    EXPECT_NEAR(glm::length(mesh.point_on(e, 1, 0) - corners[1]), 0.0, 1e-15);
  }
}

TEST(MeshPointOn, FoldsTheSquareOntoTrianglesWithAConstantJacobian) {
  // Affine on the half u + v <= 1 and mirrored onto it from the other half: each half maps
  // onto the whole triangle with the same constant Jacobian, so uniform (u, v) stay uniform.
  const Mesh mesh = build_mesh(scene_of({{{0, 0, 0}, {3, 0, 0}, {1, 2, 0}}}), 10.0);
  ASSERT_EQ(mesh.elements.size(), 1u);
  const Element& e = mesh.elements[0];
  const glm::dvec3 c0 = mesh.corner(e, 0), c1 = mesh.corner(e, 1), c2 = mesh.corner(e, 2);
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    double u = unit(random), v = unit(random);
    const glm::dvec3 p = mesh.point_on(e, u, v);
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    const glm::dvec3 affine = c0 + u * (c1 - c0) + v * (c2 - c0);
    EXPECT_NEAR(glm::length(p - affine), 0.0, 1e-14) << "u " << u << " v " << v;
  }
}

TEST(MeshBuild, RejectsANonPositiveMaxEdge) {
  const Scene scene = scene_of({{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}});
  for (const double max_edge : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(build_mesh(scene, max_edge), InputError) << "max edge " << max_edge;
  }
}

TEST(MeshBuild, DefaultMaxEdgeIsAFractionOfTheSceneDiagonal) {
  const Scene scene =
      scene_of({{{0, 0, 0}, {2, 0, 0}, {2, 0, 1}}, {{0, 3, 0}, {1, 3, 0}, {0, 3, 1}}});
  EXPECT_NEAR(default_max_edge(scene), std::sqrt(4.0 + 9.0 + 1.0) * kDefaultMaxEdgeFraction, 1e-15);
}

}  // namespace
}  // namespace radiosity
