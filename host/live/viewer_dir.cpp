// Where `radiosity serve` finds the viewer's files.
#include "live/viewer_dir.h"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "util/input_error.h"

namespace radiosity {

namespace {

namespace fs = std::filesystem;

// share/radiosity/viewer under the prefix of /proc/self/exe, or empty.
fs::path installed_viewer_dir() {
  std::error_code error;
  const fs::path program = fs::read_symlink("/proc/self/exe", error);
  if (error) return {};
  return program.parent_path().parent_path() / "share" / "radiosity" / "viewer";
}

}  // namespace

std::string find_viewer_dir(const std::string& given) {
  fs::path dir = given;
  if (dir.empty()) {
    dir = installed_viewer_dir();
    if (dir.empty() || !fs::exists(dir / "index.html")) dir = RADIOSITY_SOURCE_VIEWER_DIR;
  }
  if (!fs::exists(dir / "index.html")) {
    throw InputError(dir.string(), "holds no viewer (index.html); give --viewer-dir");
  }
  if (!fs::exists(dir / "node_modules" / "three")) {
    std::fprintf(stderr,
                 "warning: %s has no node_modules/three: the page cannot load "
                 "(npm ci --prefix viewer)\n",
                 dir.string().c_str());
  }
  return dir.string();
}

}  // namespace radiosity
