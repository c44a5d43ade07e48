// An OBJ file and its material libraries made into a Scene: materials resolved with defaults,
// faces cleaned into planar convex polygons.
#include "scene/obj_scene.h"

#include <map>
#include <tuple>

#include "scene/face_cleanup.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

const WarningKind kNoMaterial = {"no material", "a face without a material (no usemtl before it)",
                                 "face without a material given the default grey (rho 0.5)",
                                 "faces without a material given the default grey (rho 0.5)"};
const WarningKind kNoDiffuse = {"no Kd", "a material without Kd",
                                "material without Kd given the default Kd 0.8",
                                "materials without Kd given the default Kd 0.8"};
const WarningKind kTextureAveraged = {
    "texture averaged", "a diffuse texture (map_Kd)",
    "map_Kd texture averaged: reflectance = Kd x its mean linear colour",
    "map_Kd textures averaged: reflectance = Kd x each one's mean linear colour"};
const WarningKind kVertexColours = {
    "vertex colours", "a face without a material coloured by its vertices",
    "face without a material given the mean of its vertex colours as reflectance",
    "faces without a material given the mean of their vertex colours as reflectance"};
const WarningKind kMergedCorners = {"merged corners", "a face with repeated corners",
                                    "face with repeated corners merged",
                                    "faces with repeated corners merged"};
const WarningKind kZeroArea = {"zero area", "a zero-area face", "zero-area face dropped",
                               "zero-area faces dropped"};
const WarningKind kTriangulated = {"triangulated", "a concave or non-planar face",
                                   "concave or non-planar face split into triangles (area kept)",
                                   "concave or non-planar faces split into triangles (area kept)"};

WarningKind unknown_material(const std::string& name) {
  return {
      "unknown material", "a face whose material '" + name + "' no mtllib defines",
      "face of the unknown material '" + name + "' given the default grey (rho 0.5)",
      "faces of unknown materials (the first: '" + name + "') given the default grey (rho 0.5)"};
}
WarningKind unreadable_texture(const std::string& problem) {
  return {"unreadable texture", "a map_Kd texture that cannot be read (" + problem + ")",
          "map_Kd texture cannot be read (" + problem + "): Kd alone",
          "map_Kd textures cannot be read (the first: " + problem + "): Kd alone"};
}

class SceneBuilder {
 public:
  SceneBuilder(const ObjFile& obj, InputWarnings& warnings) : obj_(obj), warnings_(warnings) {
    scene_.source = obj.path;
  }

  void add_library(const MtlFile& mtl) {
    for (const MtlMaterial& m : mtl.materials) {
      const std::string where = mtl.path + ":" + std::to_string(m.line);
      const auto [first, added] = defined_at_.emplace(m.name, where);
      if (!added) {
        throw InputError(
            where, "material '" + m.name + "' is defined twice (first at " + first->second + ")");
      }
      slot_of_[m.name] = static_cast<int>(scene_.materials.size());
      scene_.materials.push_back(material_of(mtl, m));
    }
  }

  void add_faces() {
    for (const ObjFace& face : obj_.faces) {
      const std::string where = obj_.path + ":" + std::to_string(face.line);
      const int material = material_of_face(face, where);
      std::vector<glm::dvec3> corners;
      corners.reserve(face.corner_count);
      for (int k = 0; k < face.corner_count; ++k) {
        corners.push_back(obj_.vertices[obj_.corners_of(face)[k]]);
      }
      const CleanedFace cleaned = cleaned_face(std::move(corners));
      if (cleaned.merged_corners) warnings_.add(kMergedCorners, where);
      if (cleaned.polygons.empty()) {
        warnings_.add(kZeroArea, where);
        continue;
      }
      if (cleaned.triangulated) warnings_.add(kTriangulated, where);
      for (const std::vector<glm::dvec3>& vertices : cleaned.polygons) {
        scene_.polygons.push_back({vertices, material, face.line});
      }
    }
  }

  Scene take() {
    if (obj_.faces.empty()) {
      std::string what = "no faces (f records) in the file";
      if (obj_.points > 0 || obj_.lines > 0) {
        what += ": its " + std::to_string(obj_.points) + " points (p) and " +
                std::to_string(obj_.lines) + " lines (l) have no area to light";
      }
      throw InputError(obj_.path, what);
    }
    if (scene_.polygons.empty()) {
      throw InputError(obj_.path, "no face has an area: all " + std::to_string(obj_.faces.size()) +
                                      " have their corners in a line or at one point");
    }
    return std::move(scene_);
  }

 private:
  Material material_of(const MtlFile& mtl, const MtlMaterial& m) {
    Material material;
    material.name = m.name;
    material.emission = m.emission;
    const bool mapped = !m.diffuse_map.empty();
    if (!m.diffuse && !mapped) {
      warnings_.add(kNoDiffuse, mtl.path + ":" + std::to_string(m.line));
    }
    // A map without Kd is the texture's colour alone.
    material.reflectance = m.diffuse.value_or(glm::dvec3(mapped ? 1.0 : kMtlDefaultDiffuse));
    if (mapped) {
      const std::string where = mtl.path + ":" + std::to_string(m.diffuse_map_line);
      if (m.diffuse_map_colour) {
        material.reflectance *= *m.diffuse_map_colour;
        warnings_.add(kTextureAveraged, where);
      } else {
        if (!m.diffuse) material.reflectance = glm::dvec3(kMtlDefaultDiffuse);
        warnings_.add(unreadable_texture(m.diffuse_map_problem), where);
      }
    }
    return material;
  }

  int material_of_face(const ObjFace& face, const std::string& where) {
    if (face.material >= 0) {
      const std::string& name = obj_.material_names[face.material];
      const auto slot = slot_of_.find(name);
      if (slot != slot_of_.end()) return slot->second;
      if (!name.empty()) {
        warnings_.add(unknown_material(name), where);
        return default_grey();
      }
    }
    if (const std::optional<glm::dvec3> colour = vertex_colour(face)) {
      warnings_.add(kVertexColours, where);
      return coloured(*colour);
    }
    warnings_.add(kNoMaterial, where);
    return default_grey();
  }

  std::optional<glm::dvec3> vertex_colour(const ObjFace& face) const {
    if (obj_.colours.empty()) return std::nullopt;
    glm::dvec3 sum(0.0);
    for (int k = 0; k < face.corner_count; ++k) {
      const glm::dvec3& colour = obj_.colours[obj_.corners_of(face)[k]];
      if (colour.x < 0.0) return std::nullopt;
      sum += colour;
    }
    return sum / double(face.corner_count);
  }

  int default_grey() {
    if (default_grey_ < 0) {
      default_grey_ = static_cast<int>(scene_.materials.size());
      scene_.materials.push_back({"(default grey)", glm::dvec3(kDefaultReflectance), {}});
    }
    return default_grey_;
  }

  int coloured(const glm::dvec3& colour) {
    const auto [slot, added] = colour_slot_.emplace(std::make_tuple(colour.x, colour.y, colour.z),
                                                    static_cast<int>(scene_.materials.size()));
    if (added) scene_.materials.push_back({"(vertex colour)", colour, {}});
    return slot->second;
  }

  const ObjFile& obj_;
  InputWarnings& warnings_;
  Scene scene_;
  std::map<std::string, std::string> defined_at_;
  std::map<std::string, int> slot_of_;
  std::map<std::tuple<double, double, double>, int> colour_slot_;
  int default_grey_ = -1;
};

}  // namespace

Scene scene_of_obj(const ObjFile& obj, const std::vector<MtlFile>& libraries,
                   InputWarnings& warnings) {
  SceneBuilder builder(obj, warnings);
  for (const MtlFile& mtl : libraries) builder.add_library(mtl);
  builder.add_faces();
  return builder.take();
}

}  // namespace radiosity
