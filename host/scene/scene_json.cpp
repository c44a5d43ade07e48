// The JSON scene file: which OBJ files, camera, image size, solver settings, material overrides.
#include "scene/scene_json.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "scene/file_names.h"
#include "scene/json_limits.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

using nlohmann::json;

// Largest image side accepted from a scene file.
constexpr int kMaxImageSide = 16384;

// JSON values carry no positions, so a message points at the first line that names the key.
class JsonSource {
 public:
  JsonSource(std::string path, const std::string& text) : path_(std::move(path)), text_(text) {}

  InputError error(const std::string& key, const std::string& what) const {
    return InputError(where(key), what);
  }
  // "file:line" of the first line naming `key`.
  std::string where(const std::string& key) const {
    const auto at = text_.find(json(key).dump());
    return at == std::string::npos ? path_ : path_ + ":" + std::to_string(line_at(at));
  }
  int line_at(size_t offset) const {
    return 1 + static_cast<int>(
                   std::count(text_.begin(), text_.begin() + std::min(offset, text_.size()), '\n'));
  }

  void only_keys(const json& object, const std::string& name,
                 const std::set<std::string>& allowed) const {
    if (!object.is_object()) throw error(name, "'" + name + "' must be an object");
    for (const auto& item : object.items()) {
      if (!allowed.count(item.key())) {
        std::string list;
        for (const std::string& k : allowed) list += (list.empty() ? "" : ", ") + k;
        throw error(item.key(),
                    "unknown key '" + item.key() + "' in '" + name + "' (allowed: " + list + ")");
      }
    }
  }

  glm::dvec3 vector3(const json& object, const std::string& key) const {
    const json& v = object.at(key);
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number()) {
      throw error(key, "'" + key + "' must be an array of three numbers");
    }
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  }

  double number(const json& object, const std::string& key, double low, double high) const {
    const json& v = object.at(key);
    if (!v.is_number() || !(v.get<double>() > low && v.get<double>() < high)) {
      std::ostringstream what;
      what << "'" << key << "' must be a number between " << low << " and " << high
           << " (exclusive)";
      throw error(key, what.str());
    }
    return v.get<double>();
  }

  int integer(const json& object, const std::string& key, int low, int high) const {
    const json& v = object.at(key);
    if (!v.is_number_integer() || v.get<long long>() < low || v.get<long long>() > high) {
      throw error(key, "'" + key + "' must be a whole number from " + std::to_string(low) + " to " +
                           std::to_string(high));
    }
    return v.get<int>();
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  const std::string& text_;
};

Camera parse_camera(const JsonSource& source, const json& object) {
  source.only_keys(object, "camera", {"eye", "target", "up", "fov_deg"});
  for (const char* key : {"eye", "target"}) {
    if (!object.contains(key))
      throw source.error("camera", std::string("camera needs '") + key + "'");
  }
  Camera camera;
  camera.eye = source.vector3(object, "eye");
  camera.target = source.vector3(object, "target");
  if (object.contains("up")) camera.up = source.vector3(object, "up");
  if (object.contains("fov_deg")) camera.fov_deg = source.number(object, "fov_deg", 0.0, 180.0);
  const glm::dvec3 forward = camera.target - camera.eye;
  if (forward == glm::dvec3(0.0)) throw source.error("target", "camera target equals its eye");
  const glm::dvec3 side(forward.y * camera.up.z - forward.z * camera.up.y,
                        forward.z * camera.up.x - forward.x * camera.up.z,
                        forward.x * camera.up.y - forward.y * camera.up.x);
  if (side == glm::dvec3(0.0))
    throw source.error("up", "camera up is parallel to the view direction");
  return camera;
}

// "geometry": one OBJ path or a list of them (a modeller's scene and a light, say).
std::vector<std::string> parse_geometry(const JsonSource& source, const json& geometry) {
  const std::string need = "\"geometry\" must name an .obj file or list .obj files";
  std::vector<std::string> names;
  if (geometry.is_string()) {
    names.push_back(geometry.get<std::string>());
  } else if (geometry.is_array() && !geometry.empty() && geometry.size() <= kMaxGeometryFiles) {
    for (const json& name : geometry) {
      if (!name.is_string()) throw source.error("geometry", need);
      names.push_back(name.get<std::string>());
    }
  } else {
    throw source.error("geometry", need + " (at most " + std::to_string(kMaxGeometryFiles) + ")");
  }
  for (std::string& name : names) {
    name = beside(source.path(), name);
    if (lowercase_extension(name) != ".obj") {
      throw source.error("geometry", need + ", got '" + name + "'");
    }
  }
  return names;
}

// "materials": {"name": {"Kd": [r, g, b], "Ke": [r, g, b]}, ...}
std::vector<MaterialOverride> parse_materials(const JsonSource& source, const json& materials) {
  if (!materials.is_object()) {
    throw source.error("materials", "'materials' must be an object of material names");
  }
  std::vector<MaterialOverride> overrides;
  for (const auto& item : materials.items()) {
    const std::string& name = item.key();
    source.only_keys(item.value(), name, {"Kd", "Ke"});
    MaterialOverride o;
    o.name = name;
    o.where = source.where(name);
    const std::string prefix = "material '" + name + "': ";
    if (item.value().contains("Kd")) {
      o.reflectance = source.vector3(item.value(), "Kd");
      for (int c = 0; c < 3; ++c) {
        if (!((*o.reflectance)[c] >= 0.0 && (*o.reflectance)[c] <= 1.0)) {
          throw source.error("Kd", prefix +
                                       "Kd is not a reflectance: each channel must lie in "
                                       "[0, 1]");
        }
      }
    }
    if (item.value().contains("Ke")) {
      o.emission = source.vector3(item.value(), "Ke");
      for (int c = 0; c < 3; ++c) {
        if (!((*o.emission)[c] >= 0.0)) {
          throw source.error("Ke", prefix + "Ke is negative: emitted radiosity must be >= 0");
        }
      }
    }
    overrides.push_back(std::move(o));
  }
  return overrides;
}

}  // namespace

SceneDescription read_scene_json(const std::string& path, const std::string& text) {
  const JsonSource source(path, text);
  check_json_limits(path, text, kMaxJsonDepth);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError::at_line(path, source.line_at(e.byte > 0 ? e.byte - 1 : 0),
                              std::string("not valid JSON: ") + e.what());
  } catch (const json::exception& e) {
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
  source.only_keys(root, "scene", {"geometry", "camera", "image", "solver", "materials", "strict"});
  if (!root.contains("geometry")) {
    throw InputError(path, "a JSON scene needs \"geometry\": the path of an .obj file");
  }
  SceneDescription scene;
  scene.geometry = parse_geometry(source, root["geometry"]);
  scene.geometry_where = source.where("geometry");
  if (root.contains("materials")) scene.materials = parse_materials(source, root["materials"]);
  if (root.contains("strict")) {
    if (!root["strict"].is_boolean())
      throw source.error("strict", "'strict' must be true or false");
    scene.strict = root["strict"].get<bool>();
  }
  if (root.contains("camera")) scene.camera = parse_camera(source, root["camera"]);
  if (root.contains("image")) {
    const json& image = root["image"];
    source.only_keys(image, "image", {"width", "height"});
    if (image.contains("width"))
      scene.image_width = source.integer(image, "width", 1, kMaxImageSide);
    if (image.contains("height"))
      scene.image_height = source.integer(image, "height", 1, kMaxImageSide);
  }
  if (root.contains("solver")) {
    // Its keys and values are the command line's to check (app/settings_table.h).
    if (!root["solver"].is_object()) throw source.error("solver", "'solver' must be an object");
    scene.solver = root["solver"];
    for (const auto& item : scene.solver.items()) {
      scene.solver_where[item.key()] = source.where(item.key());
    }
  }
  return scene;
}

}  // namespace radiosity
