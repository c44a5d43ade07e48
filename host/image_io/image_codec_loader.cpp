// Loads the image module (image_codec.h) on first use.
#include <dlfcn.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "image_io/image_codec.h"

namespace radiosity {

namespace {

// Found through the program's run path: the build folder when run from it, the installed
// module's folder beside the installed program (CMakeLists.txt); kImageModuleVariable names
// another file.
constexpr const char* kModule = "libradiosity_image_io.so";
// The entry point's name carries ImageCodec's version (image_codec.h).
constexpr const char* kEntryPoint = "radiosity_image_codec_v1";

double load_seconds = 0.0;

const ImageCodec* load() {
  const auto start = std::chrono::steady_clock::now();
  const char* chosen = std::getenv(kImageModuleVariable);
  const std::string path = chosen && *chosen ? chosen : kModule;
  void* module = dlopen(path.c_str(), RTLD_LAZY | RTLD_LOCAL);
  if (!module) {
    throw std::runtime_error("cannot load the image module " + path + ": " + dlerror());
  }
  using Entry = const ImageCodec* (*)();
  const auto entry = reinterpret_cast<Entry>(dlsym(module, kEntryPoint));
  const ImageCodec* codec = entry ? entry() : nullptr;
  if (!codec) {
    throw std::runtime_error(path + " has no " + kEntryPoint +
                             ": it is not this program's version of the module");
  }
  load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return codec;
}

}  // namespace

const ImageCodec& image_codec() {
  // A load that throws leaves the static uninitialized: the next call tries again.
  static const ImageCodec* const codec = load();
  return *codec;
}

double image_codec_load_seconds() { return load_seconds; }

}  // namespace radiosity
