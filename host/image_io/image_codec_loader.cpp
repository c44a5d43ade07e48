// Loads the image module (image_codec.h) on first use.
#include <dlfcn.h>

#include <mutex>
#include <stdexcept>

#include "image_io/image_codec.h"

namespace radiosity {

namespace {

// Found through the program's run path: the build folder when run from it, lib/radiosity beside
// the installed program's bin/ (CMakeLists.txt).
constexpr const char* kModule = "libradiosity_image_io.so";

const ImageCodec* load() {
  void* module = dlopen(kModule, RTLD_LAZY | RTLD_LOCAL);
  if (!module) {
    throw std::runtime_error(std::string("cannot load the image module ") + kModule + ": " +
                             dlerror());
  }
  using Entry = const ImageCodec* (*)();
  const auto entry = reinterpret_cast<Entry>(dlsym(module, "radiosity_image_codec"));
  if (!entry) {
    throw std::runtime_error(std::string(kModule) + " has no entry point radiosity_image_codec");
  }
  return entry();
}

}  // namespace

const ImageCodec& image_codec() {
  static std::once_flag once;
  static const ImageCodec* codec = nullptr;
  // A failed load throws out of call_once, which leaves the flag unset: the next call retries.
  std::call_once(once, [] { codec = load(); });
  return *codec;
}

}  // namespace radiosity
