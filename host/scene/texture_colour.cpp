// A diffuse texture (map_Kd) reduced to one colour: radiosity gives each surface one reflectance.
#include "scene/texture_colour.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "image_io/image_codec.h"

namespace radiosity {

namespace {

// Textures of more pixels are not averaged (a 16k x 16k image is 2^28).
constexpr long long kMaxTexturePixels = 1LL << 28;

}  // namespace

std::optional<glm::dvec3> texture_mean_colour(const std::string& path, std::string* why) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    *why = std::strerror(errno);
    return std::nullopt;
  }
  if (!S_ISREG(info.st_mode)) {
    *why = "not a regular file";
    return std::nullopt;
  }
#if RADIOSITY_HAVE_TEXTURES
  double rgb[3];
  try {
    if (!image_codec().mean_colour(path, kMaxTexturePixels, rgb, why)) return std::nullopt;
  } catch (const std::runtime_error& e) {  // the image module cannot be loaded
    *why = e.what();
    return std::nullopt;
  }
  return glm::dvec3(rgb[0], rgb[1], rgb[2]);
#else
  *why = "this build has no OpenImageIO to read images";
  return std::nullopt;
#endif
}

}  // namespace radiosity
