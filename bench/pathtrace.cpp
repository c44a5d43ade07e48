// pathtrace: a reference Monte Carlo path tracer that renders a scene under the radiosity contract.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <glm/geometric.hpp>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "geometry/polygon_geometry.h"
#include "output/image_file.h"
#include "output/render.h"
#include "scene/scene_file.h"
#include "util/input_error.h"
#include "util/numbers.h"
#include "visibility/bvh.h"

namespace radiosity {
namespace {

constexpr int kMaxPathVertices = 64;
constexpr int kBouncesBeforeRoulette = 3;
constexpr double kMinSurvival = 0.05;
// Bounce rays start this fraction of the scene diagonal away from their origin, so a coplanar
// neighbour of the surface left behind cannot be hit again at the same point by rounding.
constexpr double kBounceOffsetFraction = 1e-9;
constexpr int kExitBadInput = 2;

// PCG32 (O'Neill 2014, XSH-RR output): small state, independent streams per pixel.
class Pcg32 {
 public:
  Pcg32(uint64_t seed, uint64_t stream) : increment_((stream << 1u) | 1u) {
    next();
    state_ += seed;
    next();
  }
  uint32_t next() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ull + increment_;
    const auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rotation = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rotation) | (xorshifted << ((32u - rotation) & 31u));
  }
  double uniform() { return next() * 0x1p-32; }  // in [0, 1)

 private:
  uint64_t state_ = 0;
  uint64_t increment_;
};

double max_channel(const glm::dvec3& c) { return std::max({c.x, c.y, c.z}); }

// An emitting polygon prepared for uniform area sampling through its fan of triangles.
struct Emitter {
  int polygon = 0;
  glm::dvec3 normal{0.0};
  double area = 0.0;
  glm::dvec3 radiance{0.0};          // emitted radiance: exitance / pi
  std::vector<double> fan_area_cdf;  // running area of triangles (v0, v_k+1, v_k+2)
};

struct Options {
  std::string scene_path;
  std::string image_path;
  int width = 0;  // 0: the scene's image size
  int height = 0;
  int samples_per_pixel = 64;
  uint64_t seed = 1;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
};

class PathTracer {
 public:
  explicit PathTracer(const Scene& scene) : scene_(scene), bvh_(scene.polygons) {
    normals_.reserve(scene.polygons.size());
    for (const Polygon& polygon : scene.polygons) {
      normals_.push_back(polygon_normal(polygon.vertices));
    }
    double total_power = 0.0;
    for (int p = 0; p < static_cast<int>(scene.polygons.size()); ++p) {
      const Material& material = scene.material_of(scene.polygons[p]);
      if (!material.emits()) continue;
      Emitter emitter = prepare_emitter(p);
      emitter.radiance = material.emission / kPi;
      total_power +=
          emitter.area * (material.emission.x + material.emission.y + material.emission.z);
      emitters_.push_back(std::move(emitter));
      emitter_power_cdf_.push_back(total_power);
    }
    for (double& c : emitter_power_cdf_) c /= total_power;
    if (!bvh_.nodes().empty()) {
      const BvhNode& root = bvh_.nodes().front();
      bounce_offset_ = kBounceOffsetFraction * glm::length(root.upper - root.lower);
    }
  }

  bool has_emitters() const { return !emitters_.empty(); }

  // Radiance arriving at `eye` along `direction`; `rays` counts the rays cast.
  glm::dvec3 radiance(const glm::dvec3& eye, const glm::dvec3& direction, Pcg32& rng,
                      uint64_t& rays) const {
    glm::dvec3 result(0.0);
    glm::dvec3 throughput(1.0);
    glm::dvec3 origin = eye;
    glm::dvec3 ray_direction = direction;
    PolygonBvh::Hit hit = bvh_.closest(origin, ray_direction, 0.0, HUGE_VAL, -1);
    ++rays;
    for (int vertex = 0; hit.polygon >= 0; ++vertex) {
      const glm::dvec3& normal = normals_[hit.polygon];
      if (glm::dot(normal, ray_direction) >= 0.0) break;  // the back side absorbs
      const Material& material = scene_.material_of(scene_.polygons[hit.polygon]);
      // Emission is counted only when seen directly: every later vertex gets it through the
      // light sample below, so counting it on bounce hits too would count it twice.
      if (vertex == 0) result += throughput * material.emission / kPi;
      if (max_channel(material.reflectance) <= 0.0) break;

      const glm::dvec3 point = origin + hit.t * ray_direction;
      result += throughput * direct_light(point, hit.polygon, material.reflectance, rng, rays);
      if (vertex + 1 >= kMaxPathVertices) break;

      // Cosine-weighted sampling cancels the Lambertian cos/pi against its density, leaving rho.
      throughput *= material.reflectance;
      if (vertex >= kBouncesBeforeRoulette) {
        const double survival = std::clamp(max_channel(throughput), kMinSurvival, 1.0);
        if (rng.uniform() >= survival) break;
        throughput /= survival;
      }
      origin = point;
      ray_direction = cosine_direction(normal, rng);
      hit = bvh_.closest(origin, ray_direction, bounce_offset_, HUGE_VAL, hit.polygon);
      ++rays;
    }
    return result;
  }

 private:
  Emitter prepare_emitter(int p) const {
    const std::vector<glm::dvec3>& v = scene_.polygons[p].vertices;
    Emitter emitter;
    emitter.polygon = p;
    emitter.normal = normals_[p];
    for (size_t k = 1; k + 1 < v.size(); ++k) {
      emitter.area += 0.5 * glm::length(glm::cross(v[k] - v[0], v[k + 1] - v[0]));
      emitter.fan_area_cdf.push_back(emitter.area);
    }
    return emitter;
  }

  static size_t pick(const std::vector<double>& cdf, double u) {
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
    return std::min(static_cast<size_t>(it - cdf.begin()), cdf.size() - 1);
  }

  glm::dvec3 point_on(const Emitter& emitter, Pcg32& rng) const {
    const std::vector<glm::dvec3>& v = scene_.polygons[emitter.polygon].vertices;
    const size_t k = pick(emitter.fan_area_cdf, rng.uniform() * emitter.area);
    const double s = std::sqrt(rng.uniform());
    const double t = rng.uniform();
    return (1.0 - s) * v[0] + s * (1.0 - t) * v[k + 1] + s * t * v[k + 2];
  }

  // Next-event estimate of the light reflected at `point` from one emitter sample, chosen with
  // probability proportional to power and uniformly by area on the chosen emitter.
  glm::dvec3 direct_light(const glm::dvec3& point, int polygon, const glm::dvec3& reflectance,
                          Pcg32& rng, uint64_t& rays) const {
    if (emitters_.empty()) return glm::dvec3(0.0);
    const size_t e = pick(emitter_power_cdf_, rng.uniform());
    const Emitter& emitter = emitters_[e];
    const double pick_probability =
        emitter_power_cdf_[e] - (e > 0 ? emitter_power_cdf_[e - 1] : 0.0);
    if (emitter.polygon == polygon) return glm::dvec3(0.0);  // a planar polygon cannot see itself
    const glm::dvec3 light_point = point_on(emitter, rng);

    const glm::dvec3 to_light = light_point - point;
    const double distance2 = glm::dot(to_light, to_light);
    if (distance2 <= 0.0) return glm::dvec3(0.0);
    const double distance = std::sqrt(distance2);
    const double cos_receiver = glm::dot(normals_[polygon], to_light) / distance;
    const double cos_emitter = -glm::dot(emitter.normal, to_light) / distance;
    if (cos_receiver <= 0.0 || cos_emitter <= 0.0) return glm::dvec3(0.0);
    ++rays;
    if (bvh_.occluded(point, light_point, polygon, emitter.polygon)) return glm::dvec3(0.0);
    const double geometry = cos_receiver * cos_emitter / distance2;
    return reflectance / kPi * emitter.radiance * geometry * emitter.area / pick_probability;
  }

  static glm::dvec3 cosine_direction(const glm::dvec3& normal, Pcg32& rng) {
    // Duff et al. 2017: an orthonormal basis without a branch on the normal's largest axis.
    const double sign = std::copysign(1.0, normal.z);
    const double a = -1.0 / (sign + normal.z);
    const double b = normal.x * normal.y * a;
    const glm::dvec3 tangent(1.0 + sign * normal.x * normal.x * a, sign * b, -sign * normal.x);
    const glm::dvec3 bitangent(b, sign + normal.y * normal.y * a, -normal.y);
    const double u = rng.uniform();
    const double radius = std::sqrt(u);
    const double phi = 2.0 * kPi * rng.uniform();
    return radius * std::cos(phi) * tangent + radius * std::sin(phi) * bitangent +
           std::sqrt(1.0 - u) * normal;
  }

  const Scene& scene_;
  PolygonBvh bvh_;
  std::vector<glm::dvec3> normals_;
  std::vector<Emitter> emitters_;
  std::vector<double> emitter_power_cdf_;  // normalised running power of emitters_
  double bounce_offset_ = 0.0;
};

// Pixel rays follow the rasteriser's camera, so the two images line up pixel for pixel.
struct PixelRays {
  PixelRays(const Camera& camera, int image_width, int image_height)
      : eye(camera.eye),
        forward(glm::normalize(camera.target - camera.eye)),
        width(image_width),
        height(image_height) {
    const glm::dvec3 right = glm::normalize(glm::cross(forward, camera.up));
    const double half_height = std::tan(0.5 * camera.fov_deg * kPi / 180.0);
    const double aspect = static_cast<double>(width) / height;
    right_step = half_height * aspect * right;
    up_step = half_height * glm::cross(right, forward);
  }
  // (px, py): image-plane position in pixels, (0, 0) the top-left corner.
  glm::dvec3 direction(double px, double py) const {
    return forward + (2.0 * px / width - 1.0) * right_step + (1.0 - 2.0 * py / height) * up_step;
  }
  glm::dvec3 eye;
  glm::dvec3 forward;
  glm::dvec3 right_step{0.0};
  glm::dvec3 up_step{0.0};
  int width;
  int height;
};

struct RenderStats {
  uint64_t rays = 0;
  double seconds = 0.0;
};

Image render_image(const PathTracer& tracer, const PixelRays& camera, const Options& options,
                   RenderStats& stats) {
  Image image;
  image.width = camera.width;
  image.height = camera.height;
  image.rgb.assign(3 * static_cast<size_t>(image.width) * image.height, 0.0f);
  std::atomic<int> next_row{0};
  std::vector<uint64_t> rays_per_thread(options.threads, 0);
  auto render_rows = [&](int thread) {
    uint64_t rays = 0;  // local, so threads do not share a cache line while counting
    for (int y = next_row++; y < image.height; y = next_row++) {
      for (int x = 0; x < image.width; ++x) {
        const uint64_t pixel = static_cast<uint64_t>(y) * image.width + x;
        Pcg32 rng(options.seed, pixel);
        glm::dvec3 sum(0.0);
        for (int s = 0; s < options.samples_per_pixel; ++s) {
          const double px = x + rng.uniform();
          const double py = y + rng.uniform();
          sum += tracer.radiance(camera.eye, camera.direction(px, py), rng, rays);
        }
        const glm::dvec3 mean = sum / static_cast<double>(options.samples_per_pixel);
        for (int c = 0; c < 3; ++c) image.rgb[3 * pixel + c] = static_cast<float>(mean[c]);
      }
    }
    rays_per_thread[thread] = rays;
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (int t = 0; t < options.threads; ++t) workers.emplace_back(render_rows, t);
  for (std::thread& worker : workers) worker.join();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (uint64_t rays : rays_per_thread) stats.rays += rays;
  return image;
}

int run(const Options& options) {
  const LoadedScene loaded = load_scene(options.scene_path);
  const Scene& scene = loaded.scene;
  if (!scene.camera) {
    throw InputError(options.scene_path, "no camera: pathtrace needs a JSON scene with \"camera\"");
  }
  const int width = options.width > 0 ? options.width : scene.image_width.value_or(0);
  const int height = options.height > 0 ? options.height : scene.image_height.value_or(0);
  if (width <= 0 || height <= 0) {
    throw InputError(options.scene_path,
                     "no image size: give --width and --height or \"image\" in the scene");
  }
  const PathTracer tracer(scene);
  if (!tracer.has_emitters()) {
    std::fprintf(stderr, "warning: %s has no emitting polygon; the image is black\n",
                 options.scene_path.c_str());
  }
  RenderStats stats;
  const Image image = render_image(tracer, PixelRays(*scene.camera, width, height), options, stats);
  write_image(options.image_path, image);
  std::printf("pathtrace: %dx%d, %d spp, %d threads: %.2f s, %.3g rays, %.3g rays/s -> %s\n", width,
              height, options.samples_per_pixel, options.threads, stats.seconds,
              static_cast<double>(stats.rays), stats.rays / stats.seconds,
              options.image_path.c_str());
  return 0;
}

}  // namespace
}  // namespace radiosity

int main(int argc, char** argv) {
  radiosity::Options options;
  const CLI::Range kPositive(1, std::numeric_limits<int>::max());
  CLI::App app{"Reference path tracer: renders SCENE with the radiosity solver's physics."};
  app.add_option("scene", options.scene_path, "scene file (.json with a camera)")->required();
  app.add_option("--image", options.image_path, "output image (.exr: linear radiance B/pi)")
      ->required()
      ->check([](const std::string& path) {
        return radiosity::is_image_path(path) ? "" : "must end in .exr or .png";
      });
  app.add_option("--width", options.width, "image width (default: the scene's)")->check(kPositive);
  app.add_option("--height", options.height, "image height (default: the scene's)")
      ->check(kPositive);
  app.add_option("--spp", options.samples_per_pixel, "samples per pixel")
      ->capture_default_str()
      ->check(kPositive);
  app.add_option("--seed", options.seed, "random seed")->capture_default_str();
  app.add_option("--threads", options.threads, "worker threads")
      ->capture_default_str()
      ->check(kPositive);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : radiosity::kExitBadInput;
  }
  try {
    return radiosity::run(options);
  } catch (const radiosity::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return radiosity::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
