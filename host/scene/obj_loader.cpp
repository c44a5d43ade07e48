// OBJ + MTL loading: tinyobjloader parses, a line index gives every message its file and line.
#include <tiny_obj_loader.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "scene/input_error.h"
#include "scene/scene_file.h"
#include "scene/text_file.h"
#include "scene/validate.h"

namespace radiosity {

namespace {

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string trimmed(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return std::string();
  return s.substr(begin, s.find_last_not_of(" \t\r") + 1 - begin);
}

// Visits each record of an OBJ or MTL text as (line number, keyword, rest of the line).
template <typename Visit>
void for_each_record(const std::string& text, Visit visit) {
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string keyword;
    if (!(words >> keyword)) continue;
    std::string rest;
    std::getline(words, rest);
    visit(number, keyword, trimmed(rest));
  }
}

// Parses exactly `count` finite numbers (tinyobjloader reads "nan" or "1e999" without a word).
void require_numbers(const std::string& rest, size_t min_count, size_t max_count,
                     const std::string& where, const std::string& what) {
  std::istringstream words(rest);
  std::string word;
  size_t count = 0;
  while (words >> word) {
    char* end = nullptr;
    const double value = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(value)) {
      throw InputError(where, what + ": '" + word + "' is not a finite number");
    }
    ++count;
  }
  if (count < min_count || count > max_count) {
    throw InputError(where, what + " needs " + std::to_string(min_count) +
                                (min_count == max_count ? "" : " to " + std::to_string(max_count)) +
                                " numbers, found " + std::to_string(count));
  }
}

// Where each face and material was written, checked for what tinyobjloader lets pass.
struct ObjIndex {
  std::vector<int> face_lines;
  std::vector<std::string> face_material;  // the usemtl in force, "" for none
  // Where each material was defined: "file.mtl:line" of its newmtl, Kd and Ke records.
  struct MaterialLines {
    std::string newmtl, reflectance, emission;
  };
  std::map<std::string, MaterialLines> material_where;
};

void index_mtl(const std::string& path, ObjIndex& index) {
  const std::string text = read_text_file(path);
  std::string current;
  for_each_record(text, [&](int line, const std::string& keyword, const std::string& rest) {
    const std::string where = path + ":" + std::to_string(line);
    if (keyword == "newmtl") {
      if (rest.empty()) throw InputError(where, "newmtl needs a material name");
      if (index.material_where.count(rest)) {
        throw InputError(where, "material '" + rest + "' is defined twice (first at " +
                                    index.material_where[rest].newmtl + ")");
      }
      index.material_where[rest] = {where, where, where};
      current = rest;
    } else if (keyword == "Kd" || keyword == "Ke") {
      if (current.empty()) throw InputError(where, keyword + " before any newmtl");
      require_numbers(rest, 3, 3, where, keyword + " (r g b)");
      ObjIndex::MaterialLines& lines = index.material_where[current];
      (keyword == "Kd" ? lines.reflectance : lines.emission) = where;
    }
  });
}

ObjIndex index_obj(const std::string& path, const std::string& text) {
  ObjIndex index;
  std::string material;
  long long vertex_count = 0;
  for_each_record(text, [&](int line, const std::string& keyword, const std::string& rest) {
    const std::string where = path + ":" + std::to_string(line);
    if (keyword == "v") {
      require_numbers(rest, 3, 4, where, "vertex");
      ++vertex_count;
    } else if (keyword == "f") {
      std::istringstream refs(rest);
      std::string ref;
      int corners = 0;
      while (refs >> ref) {
        char* end = nullptr;
        const long long i = std::strtoll(ref.c_str(), &end, 10);
        if (end == ref.c_str() || (*end != '\0' && *end != '/') || i == 0 ||
            (i > 0 ? i > vertex_count : -i > vertex_count)) {
          throw InputError(where, "face refers to vertex '" + ref + "', but " +
                                      std::to_string(vertex_count) + " vertices precede it");
        }
        ++corners;
      }
      if (corners < 3) {
        throw InputError(
            where, "face has " + std::to_string(corners) + " vertices; a polygon needs at least 3");
      }
      index.face_lines.push_back(line);
      index.face_material.push_back(material);
    } else if (keyword == "usemtl") {
      material = rest;
    } else if (keyword == "mtllib") {
      std::istringstream names(rest);
      std::string name;
      while (names >> name) {
        const std::string mtl = directory_of(path) + name;
        if (!std::ifstream(mtl)) {
          throw InputError(where,
                           "cannot open material library '" + mtl + "': " + std::strerror(errno));
        }
        index_mtl(mtl, index);
      }
    }
  });
  return index;
}

}  // namespace

Scene load_obj(const std::string& path) {
  const std::string text = read_text_file(path);
  const ObjIndex index = index_obj(path, text);
  if (index.face_lines.empty()) throw InputError(path, "no faces (f records) in the file");

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.mtl_search_path = directory_of(path);
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config)) throw InputError(path, trimmed(reader.Error()));

  Scene scene;
  scene.source = path;
  std::map<std::string, int> material_slot;
  for (const tinyobj::material_t& m : reader.GetMaterials()) {
    Material material;
    material.name = m.name;
    material.reflectance = {m.diffuse[0], m.diffuse[1], m.diffuse[2]};
    material.emission = {m.emission[0], m.emission[1], m.emission[2]};
    const auto where = index.material_where.find(m.name);
    if (where == index.material_where.end()) {
      validate_material(material, path, path);
    } else {
      validate_material(material, where->second.reflectance, where->second.emission);
    }
    material_slot[m.name] = static_cast<int>(scene.materials.size());
    scene.materials.push_back(material);
  }

  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  size_t face = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t corner = 0;
    for (const auto corner_count : shape.mesh.num_face_vertices) {
      const int line = index.face_lines.at(face);
      const std::string where = path + ":" + std::to_string(line);
      const std::string& name = index.face_material[face];
      const auto slot = material_slot.find(name);
      if (name.empty()) {
        throw InputError(where, "face has no material: put 'usemtl NAME' before it");
      }
      if (slot == material_slot.end()) {
        throw InputError(where, "unknown material '" + name + "' (not defined by any mtllib)");
      }
      Polygon polygon;
      polygon.material = slot->second;
      polygon.source_line = line;
      for (unsigned k = 0; k < corner_count; ++k) {
        const int v = shape.mesh.indices[corner + k].vertex_index;
        polygon.vertices.emplace_back(attrib.vertices[3 * v], attrib.vertices[3 * v + 1],
                                      attrib.vertices[3 * v + 2]);
      }
      validate_polygon(polygon, where);
      scene.polygons.push_back(std::move(polygon));
      corner += corner_count;
      ++face;
    }
  }
  if (face != index.face_lines.size()) {
    throw InputError(path, "tinyobjloader read " + std::to_string(face) + " faces, the file has " +
                               std::to_string(index.face_lines.size()));
  }
  return scene;
}

}  // namespace radiosity
