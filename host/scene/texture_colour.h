// A diffuse texture (map_Kd) reduced to one colour: radiosity gives each surface one reflectance.
#pragma once

#include <glm/vec3.hpp>
#include <optional>
#include <string>

namespace radiosity {

// The mean linear colour of the image at `path`, or nothing with the reason in `why` (not a
// regular file, unreadable, too large, or this build has no OpenImageIO or cannot load its image
// module). 8- and 16-bit images are taken as sRGB-encoded, as painted textures are, and decoded
// with the sRGB curve before averaging; half and float images (EXR, HDR) are taken as linear.
// Grey images are grey; alpha is ignored.
std::optional<glm::dvec3> texture_mean_colour(const std::string& path, std::string* why);

}  // namespace radiosity
