// Loads the image module (image_codec.h) on first use.
#include <dlfcn.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "image_io/image_codec.h"

namespace radiosity {

namespace {

constexpr const char* kModule = "libradiosity_image_io.so";
// The entry point's name carries ImageCodec's version (image_codec.h).
constexpr const char* kEntryPoint = "radiosity_image_codec_v1";

double load_seconds = 0.0;

std::string program_folder() {
  char path[PATH_MAX];
  const ssize_t length = readlink("/proc/self/exe", path, sizeof path - 1);
  if (length <= 0) return "";
  const std::string program(path, static_cast<size_t>(length));
  return program.substr(0, program.rfind('/'));
}

// Where the module may be, in order: beside the installed program (its libdir's radiosity/
// folder, RADIOSITY_IMAGE_MODULE_FROM_PROGRAM relative to the program's folder), then the build
// folder it was built in, for the programs and tests run from there. Found by path, not by the
// run path: a sanitizer's dlopen, called from its runtime, does not see the program's.
std::vector<std::string> module_paths() {
  std::vector<std::string> paths;
  const std::string folder = program_folder();
  if (!folder.empty()) {
    paths.push_back(folder + "/" + RADIOSITY_IMAGE_MODULE_FROM_PROGRAM + "/" + kModule);
  }
  paths.push_back(std::string(RADIOSITY_IMAGE_MODULE_BUILD_DIR) + "/" + kModule);
  return paths;
}

std::string module_path() {
  const char* chosen = std::getenv(kImageModuleVariable);
  if (chosen && *chosen) return chosen;
  const std::vector<std::string> paths = module_paths();
  for (const std::string& path : paths) {
    if (access(path.c_str(), F_OK) == 0) return path;
  }
  std::string tried;
  for (const std::string& path : paths) tried += (tried.empty() ? "" : ", ") + path;
  throw std::runtime_error(std::string("cannot load the image module ") + kModule +
                           ": it is in none of " + tried + " (" + kImageModuleVariable +
                           " names another file)");
}

const ImageCodec* load() {
  const auto start = std::chrono::steady_clock::now();
  const std::string path = module_path();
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
