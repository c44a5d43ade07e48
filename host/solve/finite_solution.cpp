// Light that never leaves (see the header).
#include "solve/finite_solution.h"

#include <atomic>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <memory>
#include <string>
#include <vector>

#include "geometry/polygon_geometry.h"
#include "shared/sampling.h"
#include "util/input_error.h"
#include "util/numbers.h"
#include "util/parallel_for.h"

namespace radiosity {

namespace {

// Photons leave a surface at least this far (in radians) from its plane: a grazing ray from a
// warped polygon (the Cornell box's walls are a few tenths of a degree out of plane) passes out
// through the polygon's own other half, which its ray skips. cos^2 of it is the share of
// diffuse light this keeps (99.75%).
constexpr double kMinElevation = 0.05;

// The channels in which every polygon reflects everything ("red", "red and green" or
// "red, green and blue"), or "". A scene that emits nothing has B = 0 whatever it reflects.
std::string lossless_channels(const Scene& scene) {
  bool emits = false;
  for (const Polygon& p : scene.polygons) emits |= scene.material_of(p).emits();
  if (!emits) return "";
  std::vector<std::string> names;
  for (int c = 0; c < 3; ++c) {
    bool lossless = !scene.polygons.empty();
    for (const Polygon& p : scene.polygons) lossless &= scene.material_of(p).reflectance[c] >= 1.0;
    if (lossless) names.push_back(c == 0 ? "red" : c == 1 ? "green" : "blue");
  }
  std::string list;
  for (size_t k = 0; k < names.size(); ++k) {
    list += (k == 0 ? "" : k + 1 == names.size() ? " and " : ", ") + names[k];
  }
  return list;
}

// Uniform numbers in [0, 1) from (photon, draw) alone, so that every run traces the same paths.
class PhotonNumbers {
 public:
  explicit PhotonNumbers(size_t photon) : seed_(vs_mix(photon + 1)) {}
  double next() { return vs_uniform(seed_, 0, draw_++); }

 private:
  vs_u64 seed_;
  vs_u32 draw_ = 0;
};

// A point on a polygon, uniform by area over its fan of triangles.
glm::dvec3 point_on(const std::vector<glm::dvec3>& v, PhotonNumbers& numbers) {
  double total = 0.0;
  for (size_t k = 1; k + 1 < v.size(); ++k) {
    total += glm::length(glm::cross(v[k] - v[0], v[k + 1] - v[0]));
  }
  double pick = numbers.next() * total;
  size_t k = 1;
  for (; k + 2 < v.size(); ++k) {
    const double area = glm::length(glm::cross(v[k] - v[0], v[k + 1] - v[0]));
    if (pick < area) break;
    pick -= area;
  }
  double a = numbers.next(), b = numbers.next();
  if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
  return v[0] + a * (v[k] - v[0]) + b * (v[k + 1] - v[0]);
}

// A direction about `normal` with density cos(theta) / pi (diffuse reflection), at least
// kMinElevation from the plane.
glm::dvec3 diffuse_direction(const glm::dvec3& normal, PhotonNumbers& numbers) {
  const glm::dvec3 helper =
      std::abs(normal.x) > 0.5 ? glm::dvec3(0.0, 1.0, 0.0) : glm::dvec3(1.0, 0.0, 0.0);
  const glm::dvec3 t = glm::normalize(glm::cross(helper, normal));
  const glm::dvec3 b = glm::cross(normal, t);
  const double steepest = std::cos(kMinElevation);
  const double r2 = numbers.next() * steepest * steepest, phi = 2.0 * kPi * numbers.next();
  const double r = std::sqrt(r2);
  return r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(1.0 - r2) * normal;
}

// Whether some photon's path leaves the scene or ends on a polygon's back.
bool light_escapes(const Scene& scene, const PolygonBvh& bvh, int threads) {
  std::vector<glm::dvec3> normals;
  std::vector<double> emitted;  // cumulative A E over the polygons, to start photons by power
  glm::dvec3 lower(INFINITY), upper(-INFINITY);
  double total = 0.0;
  for (const Polygon& p : scene.polygons) {
    normals.push_back(polygon_normal(p.vertices));
    const glm::dvec3& e = scene.material_of(p).emission;
    total += polygon_area(p.vertices) * (e.x + e.y + e.z);
    emitted.push_back(total);
    for (const glm::dvec3& v : p.vertices) {
      lower = glm::min(lower, v);
      upper = glm::max(upper, v);
    }
  }
  const double reach = 2.0 * glm::length(upper - lower);
  const double t_min = 1e-9 * reach;
  std::atomic<bool> escaped{false};
  parallel_for(kClosednessPhotons, threads, 16, [&](size_t begin, size_t end) {
    for (size_t photon = begin; photon < end && !escaped; ++photon) {
      PhotonNumbers numbers(photon);
      const double pick = numbers.next() * total;
      int at = 0;
      while (at + 1 < static_cast<int>(emitted.size()) && emitted[at] <= pick) ++at;
      glm::dvec3 origin = point_on(scene.polygons[at].vertices, numbers);
      for (int bounce = 0; bounce < kClosednessBounces; ++bounce) {
        const glm::dvec3 direction = diffuse_direction(normals[at], numbers);
        const PolygonBvh::Hit hit = bvh.closest(origin, direction, t_min, reach, at);
        if (hit.polygon < 0 || glm::dot(normals[hit.polygon], direction) >= 0.0) {
          escaped = true;
          break;
        }
        origin += hit.t * direction;
        at = hit.polygon;
      }
    }
  });
  return escaped;
}

}  // namespace

void require_finite_solution(const Scene& scene, const SolveSettings& settings,
                             const PolygonBvh* bvh) {
  const std::string channels = lossless_channels(scene);
  if (channels.empty()) return;
  std::unique_ptr<PolygonBvh> own;
  if (!bvh) bvh = (own = std::make_unique<PolygonBvh>(scene.polygons)).get();
  if (light_escapes(scene, *bvh, settings.threads)) return;
  throw InputError(scene.source,
                   "no finite solution: reflectance 1 in a closed scene (every surface reflects "
                   "all " +
                       channels + " light, and none of " +
                       std::to_string(kClosednessPhotons * kClosednessBounces) +
                       " diffuse bounces traced from the lights left the scene); make a "
                       "reflectance less than 1 or open the scene");
}

}  // namespace radiosity
