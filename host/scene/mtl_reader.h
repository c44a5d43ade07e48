// Reading MTL text: each material's Kd, Ke and map_Kd with the lines they were written on.
#pragma once

#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scene/input_warnings.h"

namespace radiosity {

struct MtlMaterial {
  std::string name;
  int line = 0;                       // of its newmtl
  std::optional<glm::dvec3> diffuse;  // Kd, checked to lie in [0, 1]
  glm::dvec3 emission{0.0};           // Ke, checked to be >= 0
  std::string diffuse_map;            // map_Kd's file name as written, "" for none
  int diffuse_map_line = 0;
  // What the loader made of the map: its mean linear colour, or why it has none.
  std::optional<glm::dvec3> diffuse_map_colour;
  std::string diffuse_map_problem;
};

struct MtlFile {
  std::string path;
  std::vector<MtlMaterial> materials;
};

// Parses MTL text; throws InputError at file:line for what has no sensible reading (a number
// that is not finite, a reflectance outside [0, 1], negative emission, a material defined
// twice), and counts in `warnings` what is read with a default.
MtlFile read_mtl(const std::string& path, const std::string& text, InputWarnings& warnings);

}  // namespace radiosity
