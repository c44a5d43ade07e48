// Visibility between elements: the unoccluded fraction of stratified rays between them.
#include "visibility/visibility.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <glm/geometric.hpp>

#include "mesh/polygon_geometry.h"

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

ElementVisibility::ElementVisibility(const Mesh& mesh, const PolygonBvh& bvh, int rays)
    : mesh_(mesh), bvh_(bvh), rays_(rays) {}

namespace {

// SplitMix64 (Steele, Lea and Flood 2014): a small, fast, well-mixed generator.
class SplitMix {
 public:
  explicit SplitMix(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  uint64_t state_;
};

// Fills points[0..n) with an N-rooks pattern: one sample in every row and every column stratum.
void rook_samples(const Mesh& mesh, const Element& e, int n, SplitMix& random,
                  glm::dvec3* points) {
  std::array<int, kMaxVisibilityRays> column;
  for (int k = 0; k < n; ++k) column[k] = k;
  for (int k = n - 1; k > 0; --k) std::swap(column[k], column[random.next() % (k + 1)]);
  for (int k = 0; k < n; ++k) {
    const double u = (k + random.uniform()) / n;
    const double v = (column[k] + random.uniform()) / n;
    points[k] = mesh.point_on(e, u, v);
  }
}

}  // namespace

double ElementVisibility::between(int a, int b) const {
  const int first = std::min(a, b), second = std::max(a, b);
  SplitMix random((static_cast<uint64_t>(first) << 32) ^ static_cast<uint64_t>(second));
  std::array<glm::dvec3, kMaxVisibilityRays> from, to;
  const Element& e_first = mesh_.elements[first];
  const Element& e_second = mesh_.elements[second];
  rook_samples(mesh_, e_first, rays_, random, from.data());
  rook_samples(mesh_, e_second, rays_, random, to.data());
  int unblocked = 0;
  for (int k = 0; k < rays_; ++k) {
    unblocked += !bvh_.occluded(from[k], to[k], e_first.surface, e_second.surface);
  }
  return static_cast<double>(unblocked) / rays_;
}

}  // namespace radiosity
