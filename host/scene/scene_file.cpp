// Scene files: a Wavefront OBJ (+MTL) or a JSON wrapper that names OBJ files and adds camera,
// settings and material overrides.
#include "scene/scene_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <set>

#include "scene/file_names.h"
#include "scene/lighting_check.h"
#include "scene/scene_json.h"
#include "scene/text_encoding.h"
#include "scene/text_file.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

// The polygons and materials of `part` after those of `whole`.
void append(Scene& whole, Scene part) {
  const int offset = static_cast<int>(whole.materials.size());
  for (Polygon& p : part.polygons) {
    p.material += offset;
    whole.polygons.push_back(std::move(p));
  }
  for (Material& m : part.materials) whole.materials.push_back(std::move(m));
}

void apply_overrides(Scene& scene, const std::vector<MaterialOverride>& overrides) {
  for (const MaterialOverride& o : overrides) {
    bool found = false;
    for (Material& m : scene.materials) {
      if (m.name != o.name) continue;
      found = true;
      if (o.reflectance) m.reflectance = *o.reflectance;
      if (o.emission) m.emission = *o.emission;
    }
    if (!found) {
      std::string names;
      std::set<std::string> seen;
      for (const Material& m : scene.materials) {
        if (seen.insert(m.name).second) names += (names.empty() ? "'" : ", '") + m.name + "'";
      }
      throw InputError(o.where, "\"materials\" sets '" + o.name +
                                    "', which no OBJ file's material is (they are " + names + ")");
    }
  }
}

LoadedScene load_json_scene(const std::string& path, const LoadOptions& options) {
  const SceneDescription description =
      read_scene_json(path, decoded_text(path, read_text_file(path, kMaxJsonBytes)));
  InputWarnings warnings(options.strict || description.strict);
  LoadedScene loaded;
  for (size_t i = 0; i < description.geometry.size(); ++i) {
    const std::string& obj = description.geometry[i];
    struct stat info {};
    if (::stat(obj.c_str(), &info) != 0) {
      throw InputError(
          description.geometry_where,
          "\"geometry\" names '" + obj + "', which cannot be opened: " + std::strerror(errno));
    }
    Scene part = load_obj(obj, warnings);
    if (i == 0) {
      loaded.scene = std::move(part);
    } else {
      append(loaded.scene, std::move(part));
    }
  }
  apply_overrides(loaded.scene, description.materials);
  loaded.scene.camera = description.camera;
  loaded.scene.image_width = description.image_width;
  loaded.scene.image_height = description.image_height;
  loaded.solver = description.solver;
  loaded.solver_where = description.solver_where;
  loaded.warnings = warnings.lines();
  return loaded;
}

}  // namespace

LoadedScene load_scene(const std::string& path, const LoadOptions& options) {
  const std::string ext = lowercase_extension(path);
  LoadedScene loaded;
  if (ext == ".json") {
    loaded = load_json_scene(path, options);
  } else if (ext == ".obj") {
    InputWarnings warnings(options.strict);
    loaded.scene = load_obj(path, warnings);
    loaded.warnings = warnings.lines();
  } else {
    throw InputError(path, "unknown scene format '" + ext + "': use an .obj or a .json scene file");
  }
  for (const std::string& problem : lighting_problems(loaded.scene, path)) {
    loaded.warnings.push_back(problem);
  }
  return loaded;
}

}  // namespace radiosity
