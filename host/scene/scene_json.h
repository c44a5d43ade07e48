// The JSON scene file: which OBJ files, camera, image size, solver settings, material overrides.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace radiosity {

// Deeper nesting is refused before parsing: no scene needs it, and the parsed tree's
// destructor and dumps recurse.
constexpr int kMaxJsonDepth = 64;
// More OBJ files in one scene are refused.
constexpr size_t kMaxGeometryFiles = 1024;

// A material's Kd and/or Ke set by name in the JSON scene, over what the MTL says.
struct MaterialOverride {
  std::string name;
  std::optional<glm::dvec3> reflectance;
  std::optional<glm::dvec3> emission;
  std::string where;  // "file.json:line" of the entry
};

struct SceneDescription {
  std::vector<std::string> geometry;  // OBJ paths, relative ones made relative to the JSON
  std::string geometry_where;         // "file.json:line" of "geometry"
  std::vector<MaterialOverride> materials;
  std::optional<Camera> camera;
  std::optional<int> image_width;
  std::optional<int> image_height;
  nlohmann::json solver = nlohmann::json::object();  // unchecked: settings are not the scene's
  std::map<std::string, std::string> solver_where;  // key -> "file.json:line"
  bool strict = false;
};

// Parses a JSON scene's text; opens no file. Throws InputError at file:line.
SceneDescription read_scene_json(const std::string& path, const std::string& text);

}  // namespace radiosity
