// OBJ + MTL loading: the files read (libraries and textures found beside the OBJ), then parsed
// by the one reader and made into a Scene.
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <set>

#include "scene/file_names.h"
#include "scene/mtl_reader.h"
#include "scene/obj_reader.h"
#include "scene/obj_scene.h"
#include "scene/scene_file.h"
#include "scene/text_encoding.h"
#include "scene/text_file.h"
#include "scene/texture_colour.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

WarningKind missing_library(const std::string& path) {
  return {"missing library", "material library '" + path + "' does not exist",
          "material library '" + path + "' not found: its materials are missing",
          "material libraries not found (the first: '" + path + "'): their materials are missing"};
}

bool exists(const std::string& path) {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0 || errno != ENOENT;
}

// As beside(), but a name written on Windows (".\\wood.jpg") with its backslashes as
// slashes where only that exists.
std::string found_beside(const std::string& file, const std::string& name) {
  const std::string as_written = beside(file, name);
  if (exists(as_written) || name.find('\\') == std::string::npos) return as_written;
  std::string slashed = name;
  for (char& c : slashed) c = c == '\\' ? '/' : c;
  return exists(beside(file, slashed)) ? beside(file, slashed) : as_written;
}

// The files an mtllib record names: one name with spaces where that file exists, else one
// file per word (the record may list several).
std::vector<std::string> library_paths(const std::string& obj_path, const ObjLibrary& library) {
  std::string whole;
  for (const std::string& word : library.words) whole += (whole.empty() ? "" : " ") + word;
  if (library.words.size() > 1 && exists(found_beside(obj_path, whole))) {
    return {found_beside(obj_path, whole)};
  }
  std::vector<std::string> paths;
  for (const std::string& word : library.words) paths.push_back(found_beside(obj_path, word));
  return paths;
}

MtlFile load_mtl(const std::string& path, InputWarnings& warnings) {
  MtlFile mtl = read_mtl(path, decoded_text(path, read_text_file(path, kMaxMtlBytes)), warnings);
  for (MtlMaterial& m : mtl.materials) {
    if (m.diffuse_map.empty()) continue;
    const std::string texture = found_beside(path, m.diffuse_map);
    std::string why;
    m.diffuse_map_colour = texture_mean_colour(texture, &why);
    if (!m.diffuse_map_colour) m.diffuse_map_problem = "'" + texture + "': " + why;
  }
  return mtl;
}

}  // namespace

Scene load_obj(const std::string& path, InputWarnings& warnings) {
  const std::string text = decoded_text(path, read_text_file(path, kMaxObjBytes));
  const ObjFile obj = read_obj(path, text, warnings);
  std::vector<MtlFile> libraries;
  std::set<std::string> loaded;
  for (const ObjLibrary& library : obj.libraries) {
    for (const std::string& mtl_path : library_paths(path, library)) {
      if (!loaded.insert(mtl_path).second) continue;
      if (!exists(mtl_path)) {
        warnings.add(missing_library(mtl_path), path + ":" + std::to_string(library.line));
        continue;
      }
      libraries.push_back(load_mtl(mtl_path, warnings));
    }
  }
  return scene_of_obj(obj, libraries, warnings);
}

Scene load_obj(const std::string& path) {
  InputWarnings ignored(false);
  return load_obj(path, ignored);
}

}  // namespace radiosity
