// Mesh: the input polygons subdivided uniformly into triangle and quad elements.
#include "mesh/mesh.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "geometry/polygon_geometry.h"
#include "shared/formfactor.h"
#include "util/input_error.h"

namespace radiosity {

glm::dvec3 Mesh::point_on(const Element& e, double u, double v) const {
  ff_vec3 corners[4];
  for (int k = 0; k < e.corner_count; ++k) corners[k] = corner(e, k);
  return ff_point_on(corners, e.corner_count, u, v);
}

double default_max_edge(const Scene& scene) {
  glm::dvec3 lower(INFINITY), upper(-INFINITY);
  for (const Polygon& p : scene.polygons) {
    for (const glm::dvec3& v : p.vertices) {
      lower = glm::min(lower, v);
      upper = glm::max(upper, v);
    }
  }
  return scene.polygons.empty() ? 1.0 : glm::length(upper - lower) * kDefaultMaxEdgeFraction;
}

namespace {

// Above this many elements the mesh would not fit any machine's memory in a useful way.
constexpr long long kMaxElements = 100'000'000;

int divisions(double length, double max_edge) {
  return std::max(1, static_cast<int>(std::ceil(length / max_edge - 1e-9)));
}

class MeshBuilder {
 public:
  explicit MeshBuilder(Mesh& mesh) : mesh_(mesh) {}

  // Splits triangle (a, b, c) into n^2 triangles on a regular lattice.
  void add_triangle(int surface, const glm::dvec3& normal, const glm::dvec3& a, const glm::dvec3& b,
                    const glm::dvec3& c, int n) {
    const int base = static_cast<int>(mesh_.vertices.size());
    const auto index = [&](int i, int j) { return base + i * (n + 1) - i * (i - 1) / 2 + j; };
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        mesh_.vertices.push_back(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n));
      }
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; i + j < n; ++j) {
        add_element(surface, normal, {index(i, j), index(i + 1, j), index(i, j + 1)});
        if (i + j < n - 1) {
          add_element(surface, normal, {index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)});
        }
      }
    }
  }

  // Splits the quad (a, b, c, d) into an nu x nv grid by bilinear interpolation.
  void add_quad(int surface, const glm::dvec3& normal, const std::vector<glm::dvec3>& q, int nu,
                int nv) {
    const int base = static_cast<int>(mesh_.vertices.size());
    const auto index = [&](int i, int j) { return base + j * (nu + 1) + i; };
    for (int j = 0; j <= nv; ++j) {
      for (int i = 0; i <= nu; ++i) {
        const double u = double(i) / nu, v = double(j) / nv;
        mesh_.vertices.push_back((1 - u) * (1 - v) * q[0] + u * (1 - v) * q[1] + u * v * q[2] +
                                 (1 - u) * v * q[3]);
      }
    }
    for (int j = 0; j < nv; ++j) {
      for (int i = 0; i < nu; ++i) {
        add_element(surface, normal,
                    {index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)});
      }
    }
  }

 private:
  void add_element(int surface, const glm::dvec3& normal, std::initializer_list<int> corners) {
    Element e;
    e.surface = surface;
    e.normal = normal;
    e.corner_count = static_cast<int>(corners.size());
    std::copy(corners.begin(), corners.end(), e.corners.begin());
    std::vector<glm::dvec3> points;
    for (int k = 0; k < e.corner_count; ++k) points.push_back(mesh_.vertices[e.corners[k]]);
    e.area = polygon_area(points);
    e.centroid = polygon_centroid(points);
    mesh_.elements.push_back(e);
  }

  Mesh& mesh_;
};

double longest_edge(const std::vector<glm::dvec3>& v) {
  double longest = 0.0;
  for (size_t k = 0; k < v.size(); ++k) {
    longest = std::max(longest, glm::length(v[(k + 1) % v.size()] - v[k]));
  }
  return longest;
}

// How often a polygon is split along its sides: a quad nu x nv times, a triangle or each
// triangle of an n-gon's fan n = nu = nv times.
struct Divisions {
  int nu = 1, nv = 1;
};

// The longest side of a quad's elements over their shortest, at most: an element's form factors
// are taken at its centre (or a few samples), which misses the near field of a long element
// (a 50 x 1 strip of a 1000 x 1 x 1 corridor sees its end cap from 25 away, where its near end
// receives most of the light: -80% of the corridor's power).
constexpr double kMaxElementAspect = 2.0;
// But no element is made shorter than max_edge over this for its aspect: a sliver polygon
// (1000 x 1e-6) stays a row of slivers instead of a billion elements.
constexpr double kMaxAspectRefinement = 32.0;

Divisions divisions_of(const std::vector<glm::dvec3>& v, double max_edge) {
  if (v.size() == 4) {
    const double u = std::max(glm::length(v[1] - v[0]), glm::length(v[2] - v[3]));
    const double w = std::max(glm::length(v[3] - v[0]), glm::length(v[2] - v[1]));
    Divisions d{divisions(u, max_edge), divisions(w, max_edge)};
    // Split the long side further until the elements' aspect is bounded.
    const double shortest = max_edge / kMaxAspectRefinement;
    if (u > 0.0 && w > 0.0) {
      d.nu = std::max(d.nu, divisions(u, std::max(kMaxElementAspect * w / d.nv, shortest)));
      d.nv = std::max(d.nv, divisions(w, std::max(kMaxElementAspect * u / d.nu, shortest)));
    }
    return d;
  }
  const int n = divisions(v.size() == 3 ? longest_edge(v) : fan_longest_edge(v), max_edge);
  return {n, n};
}

long long element_count(const std::vector<glm::dvec3>& v, const Divisions& d) {
  const long long per_triangle = static_cast<long long>(d.nu) * d.nv;
  return v.size() == 4 ? per_triangle : per_triangle * static_cast<long long>(v.size() - 2);
}

}  // namespace

Mesh build_mesh(const Scene& scene, double max_edge) {
  if (!(max_edge > 0.0) || !std::isfinite(max_edge)) {
    throw InputError("--max-edge", "must be a positive length, got " + std::to_string(max_edge));
  }
  // Count first, so an absurd max-edge is refused before memory is spent.
  std::vector<Divisions> splits;
  long long expected = 0;
  for (const Polygon& p : scene.polygons) {
    splits.push_back(divisions_of(p.vertices, max_edge));
    expected += element_count(p.vertices, splits.back());
  }
  if (expected > kMaxElements) {
    throw InputError("--max-edge", "a max edge of " + std::to_string(max_edge) + " would make " +
                                       std::to_string(expected) + " elements, more than the " +
                                       std::to_string(kMaxElements) + " allowed");
  }

  Mesh mesh;
  mesh.elements.reserve(static_cast<size_t>(expected));
  MeshBuilder builder(mesh);
  for (size_t s = 0; s < scene.polygons.size(); ++s) {
    // Elements lie in the polygon's plane (validation lets measured polygons warp a little), so
    // their corners and their normal agree and form factors stay reciprocal.
    const std::vector<glm::dvec3> v = projected_onto_plane(scene.polygons[s].vertices);
    const glm::dvec3 normal = polygon_normal(v);
    const int surface = static_cast<int>(s);
    if (v.size() == 4) {
      builder.add_quad(surface, normal, v, splits[s].nu, splits[s].nv);
    } else {
      for (size_t k = 1; k + 1 < v.size(); ++k) {
        builder.add_triangle(surface, normal, v[0], v[k], v[k + 1], splits[s].nu);
      }
    }
  }
  return mesh;
}

}  // namespace radiosity
