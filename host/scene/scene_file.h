// Scene files: a Wavefront OBJ (+MTL) or a JSON wrapper that names one and adds camera and
// settings.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "scene/scene.h"

namespace radiosity {

struct LoadedScene {
  Scene scene;
  nlohmann::json solver = nlohmann::json::object();  // the JSON file's "solver" object, if any
  std::map<std::string, std::string> solver_where;   // key -> "file.json:line" for messages
};

// Loads and validates a `.obj` or `.json` scene; throws InputError naming file and line.
LoadedScene load_scene(const std::string& path);

// Loads and validates an OBJ file and the MTL libraries it names.
Scene load_obj(const std::string& path);

}  // namespace radiosity
