// Image file formats by extension, known whether or not this build can write images.
#include "output/image_format.h"

#include <algorithm>
#include <cctype>

namespace radiosity {

ImageFormat image_format_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
    return ImageFormat::kNone;
  }
  std::string extension = path.substr(dot + 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == "exr") return ImageFormat::kExr;
  if (extension == "png") return ImageFormat::kPng;
  return ImageFormat::kNone;
}

}  // namespace radiosity
