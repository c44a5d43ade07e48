// Output file formats by extension, known whether or not this build can write images.
#include "output/image_format.h"

#include <algorithm>
#include <cctype>

namespace radiosity {

namespace {

// After the last dot of the file name, lower-cased; empty when there is none.
std::string lowercase_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string extension = path.substr(dot + 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

}  // namespace

ImageFormat image_format_of(const std::string& path) {
  const std::string extension = lowercase_extension(path);
  if (extension == "exr") return ImageFormat::kExr;
  if (extension == "png") return ImageFormat::kPng;
  return ImageFormat::kNone;
}

ExportFormat export_format_of(const std::string& path) {
  const std::string extension = lowercase_extension(path);
  if (extension == "glb") return ExportFormat::kGlb;
  if (extension == "ply") return ExportFormat::kPly;
  return ExportFormat::kNone;
}

}  // namespace radiosity
