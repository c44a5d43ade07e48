// Scene files: a Wavefront OBJ (+MTL) or a JSON wrapper that names one and adds camera and
// settings.
#include "scene/scene_file.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "scene/input_error.h"
#include "scene/text_file.h"

namespace radiosity {

namespace {

using nlohmann::json;

// Largest image side accepted from a scene file.
constexpr int kMaxImageSide = 16384;

std::string lowercase_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// JSON values carry no positions, so a message points at the first line that names the key.
class JsonSource {
 public:
  JsonSource(std::string path, std::string text) : path_(std::move(path)), text_(std::move(text)) {}

  InputError error(const std::string& key, const std::string& what) const {
    return InputError(where(key), what);
  }
  // "file:line" of the first line naming `key`.
  std::string where(const std::string& key) const {
    const auto at = text_.find("\"" + key + "\"");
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

 private:
  std::string path_;
  std::string text_;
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

LoadedScene load_json_scene(const std::string& path) {
  const std::string text = read_text_file(path);
  const JsonSource source(path, text);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError::at_line(path, source.line_at(e.byte > 0 ? e.byte - 1 : 0),
                              std::string("not valid JSON: ") + e.what());
  }
  source.only_keys(root, "scene", {"geometry", "camera", "image", "solver"});
  if (!root.contains("geometry") || !root["geometry"].is_string()) {
    throw InputError(path, "a JSON scene needs \"geometry\": the path of an .obj file");
  }
  const auto slash = path.find_last_of('/');
  const std::string directory = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  std::string geometry = root["geometry"].get<std::string>();
  if (geometry.empty() || geometry[0] != '/') geometry = directory + geometry;
  if (lowercase_extension(geometry) != ".obj") {
    throw source.error("geometry", "\"geometry\" must name an .obj file, got '" + geometry + "'");
  }

  if (!std::ifstream(geometry)) {
    throw source.error("geometry", "\"geometry\" names '" + geometry +
                                       "', which cannot be opened: " + std::strerror(errno));
  }
  LoadedScene loaded;
  loaded.scene = load_obj(geometry);
  if (root.contains("camera")) loaded.scene.camera = parse_camera(source, root["camera"]);
  if (root.contains("image")) {
    const json& image = root["image"];
    source.only_keys(image, "image", {"width", "height"});
    if (image.contains("width"))
      loaded.scene.image_width = source.integer(image, "width", 1, kMaxImageSide);
    if (image.contains("height"))
      loaded.scene.image_height = source.integer(image, "height", 1, kMaxImageSide);
  }
  if (root.contains("solver")) {
    source.only_keys(
        root["solver"], "solver",
        {"method", "backend", "form_factor", "visibility_rays", "receiver_samples", "max_edge",
         "tolerance", "max_iterations", "eps", "min_area", "max_depth", "shadow_eps"});
    loaded.solver = root["solver"];
    for (const auto& item : loaded.solver.items()) {
      loaded.solver_where[item.key()] = source.where(item.key());
    }
  }
  return loaded;
}

}  // namespace

LoadedScene load_scene(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  if (ext == ".json") return load_json_scene(path);
  if (ext == ".obj") {
    LoadedScene loaded;
    loaded.scene = load_obj(path);
    return loaded;
  }
  throw InputError(path, "unknown scene format '" + ext + "': use an .obj or a .json scene file");
}

}  // namespace radiosity
