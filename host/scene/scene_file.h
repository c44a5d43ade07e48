// Scene files: a Wavefront OBJ (+MTL) or a JSON wrapper that names OBJ files and adds camera,
// settings and material overrides.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/input_warnings.h"
#include "scene/scene.h"

namespace radiosity {

struct LoadOptions {
  bool strict = false;  // every default the loader would take is an error instead
};

struct LoadedScene {
  Scene scene;
  nlohmann::json solver = nlohmann::json::object();  // the JSON file's "solver" object, if any
  std::map<std::string, std::string> solver_where;   // key -> "file.json:line" for messages
  std::vector<std::string> warnings;  // one line each, "file:line: what", without "warning: "
};

// Loads and validates a `.obj` or `.json` scene; throws InputError naming file and line.
LoadedScene load_scene(const std::string& path, const LoadOptions& options = {});

// Loads an OBJ file and the MTL libraries it names, counting the defaults taken in `warnings`.
Scene load_obj(const std::string& path, InputWarnings& warnings);
// The same, forgiving, its warnings dropped: for scenes known to be good.
Scene load_obj(const std::string& path);

}  // namespace radiosity
