// libFuzzer harness: OBJ and MTL text through the reader, the defaults and the face cleanup,
// forgiving and strict. Any outcome but a Scene or an InputError is a bug.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "scene/input_warnings.h"
#include "scene/lighting_check.h"
#include "scene/mtl_reader.h"
#include "scene/obj_reader.h"
#include "scene/obj_scene.h"
#include "scene/text_encoding.h"
#include "util/input_error.h"

namespace {

// The input is the OBJ text, then optionally this line and the text of its material library.
const std::string kMtlSeparator = "\n#### fuzz.mtl ####\n";

void load(const std::string& obj_bytes, const std::string& mtl_bytes, bool strict) {
  using namespace radiosity;
  InputWarnings warnings(strict);
  const ObjFile obj = read_obj("fuzz.obj", decoded_text("fuzz.obj", obj_bytes), warnings);
  const std::vector<MtlFile> libraries = {
      read_mtl("fuzz.mtl", decoded_text("fuzz.mtl", mtl_bytes), warnings)};
  const Scene scene = scene_of_obj(obj, libraries, warnings);
  for (const Polygon& p : scene.polygons) {
    if (p.vertices.size() < 3 || p.material < 0 ||
        p.material >= static_cast<int>(scene.materials.size())) {
      std::abort();
    }
  }
  for (const Material& m : scene.materials) {
    for (int c = 0; c < 3; ++c) {
      if (!(m.reflectance[c] >= 0.0 && m.reflectance[c] <= 1.0 && m.emission[c] >= 0.0)) {
        std::abort();
      }
    }
  }
  lighting_problems(scene, "fuzz.obj");
  warnings.lines();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t split = input.find(kMtlSeparator);
  const std::string obj = input.substr(0, split);
  const std::string mtl =
      split == std::string::npos ? "" : input.substr(split + kMtlSeparator.size());
  for (const bool strict : {false, true}) {
    try {
      load(obj, mtl, strict);
    } catch (const radiosity::InputError&) {
    }
  }
  return 0;
}
