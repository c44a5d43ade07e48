// Rendering the solution: a z-buffered rasteriser of the elements seen from a pinhole camera.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

#include "mesh/mesh.h"
#include "output/vertex_field.h"
#include "scene/scene.h"

namespace radiosity {

// Linear RGB radiance (B / pi), row-major, the first row at the top of the picture.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // 3 * width * height
};

// A line drawn over the picture, in front of everything (thesis figure 3.10: links).
struct ColoredSegment {
  glm::dvec3 from{0.0};
  glm::dvec3 to{0.0};
  glm::dvec3 radiance{0.0};  // the line's colour, in the image's units
};

struct RenderOptions {
  int width = 512;
  int height = 512;
  Camera camera;
  bool flat = false;  // flat: each element its own B; otherwise Gouraud from the vertex field
  bool wireframe = false;  // overlay the element edges (thesis figure 7.3)
  int supersample = 3;     // samples per pixel along each axis, box-filtered
  std::vector<ColoredSegment> segments;
};

Image render(const Mesh& mesh, const std::vector<glm::dvec3>& element_radiosity,
             const RenderOptions& options);

}  // namespace radiosity
