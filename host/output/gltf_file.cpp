// glTF 2.0 binary export. The container is written here rather than through tinygltf: it is a
// 12-byte header and two chunks (the JSON, made with nlohmann::json as the report is, and one
// binary buffer), and every accessor would be filled by hand either way.
#include "output/gltf_file.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "util/numbers.h"

namespace radiosity {

namespace {

using nlohmann::json;

constexpr std::uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942;   // "BIN\0"
constexpr int kFloat = 5126, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
// The camera's near plane, as a fraction of the distance from the eye to the target.
constexpr double kNearFraction = 1e-3;

void append_u32(std::string& bytes, std::uint32_t value) {
  const unsigned char le[4] = {
      static_cast<unsigned char>(value), static_cast<unsigned char>(value >> 8),
      static_cast<unsigned char>(value >> 16), static_cast<unsigned char>(value >> 24)};
  bytes.append(reinterpret_cast<const char*>(le), 4);
}

// The binary buffer, each view starting on a 4-byte boundary as accessors of floats and
// 32-bit indices need.
class BinaryBuffer {
 public:
  // Adds a view of `data` and returns its index in `views`.
  template <class T>
  int add_view(const std::vector<T>& data, int target, json& views) {
    while (bytes_.size() % 4 != 0) bytes_.push_back('\0');
    const std::size_t offset = bytes_.size();
    bytes_.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(T));
    views.push_back({{"buffer", 0},
                     {"byteOffset", offset},
                     {"byteLength", data.size() * sizeof(T)},
                     {"target", target}});
    return static_cast<int>(views.size()) - 1;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

json vec3_accessor(int view, const std::vector<glm::vec3>& values, bool with_bounds) {
  json accessor = {
      {"bufferView", view}, {"componentType", kFloat}, {"count", values.size()}, {"type", "VEC3"}};
  if (with_bounds && !values.empty()) {
    glm::vec3 lo = values.front(), hi = values.front();
    for (const glm::vec3& v : values) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
    accessor["min"] = {lo.x, lo.y, lo.z};
    accessor["max"] = {hi.x, hi.y, hi.z};
  }
  return accessor;
}

// A node that places a glTF camera (looking down its -Z, +Y up) at the scene's camera.
json camera_node(const Camera& camera) {
  const glm::dvec3 forward = glm::normalize(camera.target - camera.eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, camera.up));
  const glm::dvec3 up = glm::cross(right, forward);
  const glm::dquat rotation = glm::normalize(glm::quat_cast(glm::dmat3(right, up, -forward)));
  return {{"name", "scene camera"},
          {"camera", 0},
          {"translation", {camera.eye.x, camera.eye.y, camera.eye.z}},
          {"rotation", {rotation.x, rotation.y, rotation.z, rotation.w}}};
}

}  // namespace

std::string glb_bytes(const ExportedMesh& mesh, const std::optional<Camera>& camera,
                      double aspect_ratio) {
  // glTF has no empty buffer views or accessors.
  if (mesh.triangles.empty()) throw std::runtime_error("no triangles to export");
  json views = json::array();
  BinaryBuffer buffer;
  const int positions = buffer.add_view(mesh.positions, kArrayBuffer, views);
  const int colours = buffer.add_view(mesh.colour, kArrayBuffer, views);
  const int radiance = buffer.add_view(mesh.radiance, kArrayBuffer, views);
  const int indices = buffer.add_view(mesh.triangles, kElementArrayBuffer, views);

  json accessors = json::array({vec3_accessor(positions, mesh.positions, true),
                                vec3_accessor(colours, mesh.colour, false),
                                vec3_accessor(radiance, mesh.radiance, false),
                                {{"bufferView", indices},
                                 {"componentType", kUnsignedInt},
                                 {"count", 3 * mesh.triangles.size()},
                                 {"type", "SCALAR"}}});
  json gltf = {
      {"asset",
       {{"version", "2.0"},
        {"generator", "radiosity " RADIOSITY_VERSION},
        {"extras",
         {{"radiance_attribute", "_RADIANCE"},
          {"exposure_scale", mesh.exposure_scale},
          {"note", "COLOR_0 = min(1, exposure_scale * _RADIANCE), linear"}}}}},
      {"extensionsUsed", {"KHR_materials_unlit"}},
      {"scene", 0},
      {"buffers", {{{"byteLength", buffer.bytes().size()}}}},
      {"bufferViews", views},
      {"accessors", accessors},
      {"materials",
       {{{"name", "radiosity"},
         {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0}}},
         {"extensions", {{"KHR_materials_unlit", json::object()}}}}}},
      {"meshes",
       {{{"name", "solved mesh"},
         {"primitives",
          {{{"attributes", {{"POSITION", 0}, {"COLOR_0", 1}, {"_RADIANCE", 2}}},
            {"indices", 3},
            {"material", 0}}}}}}},
  };
  json nodes = json::array({{{"name", "solved mesh"}, {"mesh", 0}}});
  if (camera) {
    nodes.push_back(camera_node(*camera));
    const double distance = glm::length(camera->target - camera->eye);
    gltf["cameras"] = {{{"type", "perspective"},
                        {"perspective",
                         {{"yfov", camera->fov_deg * kPi / 180.0},
                          {"aspectRatio", aspect_ratio},
                          {"znear", kNearFraction * distance}}}}};
  }
  gltf["scenes"] = {{{"nodes", camera ? json{0, 1} : json{0}}}};
  gltf["nodes"] = nodes;

  std::string text = gltf.dump();
  while (text.size() % 4 != 0) text.push_back(' ');
  std::string binary = buffer.bytes();
  while (binary.size() % 4 != 0) binary.push_back('\0');
  const std::size_t total = 12 + 8 + text.size() + 8 + binary.size();
  if (total > UINT32_MAX) {
    throw std::runtime_error("the mesh is too large for a .glb (4 GiB at most)");
  }
  std::string glb;
  append_u32(glb, kGlbMagic);
  append_u32(glb, 2);
  append_u32(glb, static_cast<std::uint32_t>(total));
  append_u32(glb, static_cast<std::uint32_t>(text.size()));
  append_u32(glb, kJsonChunk);
  glb += text;
  append_u32(glb, static_cast<std::uint32_t>(binary.size()));
  append_u32(glb, kBinChunk);
  glb += binary;
  return glb;
}

void write_glb(OutputFile& file, const ExportedMesh& mesh, const std::optional<Camera>& camera,
               double aspect_ratio) {
  std::string glb;
  try {
    glb = glb_bytes(mesh, camera, aspect_ratio);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file.path() + ": " + e.what());
  }
  file.write(glb);
}

}  // namespace radiosity
