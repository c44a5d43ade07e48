// A diffuse texture (map_Kd) reduced to one colour: radiosity gives each surface one reflectance.
#include "scene/texture_colour.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <vector>

#if RADIOSITY_HAVE_TEXTURES
#include <OpenImageIO/imageio.h>
#endif

namespace radiosity {

namespace {

// Textures of more pixels are not averaged (a 16k x 16k image is 2^28).
constexpr long long kMaxTexturePixels = 1LL << 28;

#if RADIOSITY_HAVE_TEXTURES
double linear_of_srgb(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

std::optional<glm::dvec3> mean_of_image(const std::string& path, std::string* why) {
  auto input = OIIO::ImageInput::open(path);
  if (!input) {
    *why = OIIO::geterror();
    return std::nullopt;
  }
  const OIIO::ImageSpec& spec = input->spec();
  const long long pixels = static_cast<long long>(spec.width) * spec.height * spec.depth;
  if (pixels <= 0 || pixels > kMaxTexturePixels || spec.nchannels < 1) {
    *why = "an image of " + std::to_string(pixels) + " pixels (at most 2^28 are averaged)";
    return std::nullopt;
  }
  const bool encoded = spec.format.basetype == OIIO::TypeDesc::UINT8 ||
                       spec.format.basetype == OIIO::TypeDesc::UINT16;
  const int channels = spec.nchannels >= 3 ? 3 : 1;
  constexpr int kRowsAtOnce = 64;
  std::vector<float> rows(static_cast<size_t>(spec.width) * kRowsAtOnce * channels);
  glm::dvec3 sum(0.0);
  for (int z = 0; z < spec.depth; ++z) {
    for (int y = spec.y; y < spec.y + spec.height; y += kRowsAtOnce) {
      const int end = std::min(y + kRowsAtOnce, spec.y + spec.height);
      if (!input->read_scanlines(0, 0, y, end, spec.z + z, 0, channels, OIIO::TypeDesc::FLOAT,
                                 rows.data())) {
        *why = input->geterror();
        return std::nullopt;
      }
      const size_t values = static_cast<size_t>(end - y) * spec.width * channels;
      for (size_t i = 0; i < values; i += channels) {
        for (int c = 0; c < 3; ++c) {
          // Reflectance lies in [0, 1]; NaN texels count as black.
          const double texel = rows[i + (channels == 3 ? c : 0)];
          const double v = texel > 0.0 ? std::min(texel, 1.0) : 0.0;
          sum[c] += encoded ? linear_of_srgb(v) : v;
        }
      }
    }
  }
  return sum / double(pixels);
}
#endif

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
  return mean_of_image(path, why);
#else
  *why = "this build has no OpenImageIO to read images";
  return std::nullopt;
#endif
}

}  // namespace radiosity
