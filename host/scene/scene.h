// Scene: the input polygons with their materials, an optional camera and image size.
#pragma once

#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

namespace radiosity {

// A diffuse material: reflectance rho in [0,1] and emitted radiosity E (exitance) per channel.
struct Material {
  std::string name;
  glm::dvec3 reflectance{0.0};
  glm::dvec3 emission{0.0};
  bool emits() const { return emission.x > 0.0 || emission.y > 0.0 || emission.z > 0.0; }
};

// One input face: a planar convex polygon, vertices in counter-clockwise order seen from the
// side its normal points to (the lit side).
struct Polygon {
  std::vector<glm::dvec3> vertices;
  int material = 0;
  int source_line = 0;  // line of the `f` record in the OBJ file, for messages
};

struct Camera {
  glm::dvec3 eye{0.0};
  glm::dvec3 target{0.0, 0.0, 1.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double fov_deg = 45.0;  // vertical field of view
};

struct Scene {
  std::string source;  // the file the scene came from
  std::vector<Polygon> polygons;
  std::vector<Material> materials;
  std::optional<Camera> camera;
  std::optional<int> image_width;
  std::optional<int> image_height;

  const Material& material_of(const Polygon& p) const { return materials[p.material]; }
};

}  // namespace radiosity
