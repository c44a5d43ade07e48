// Output file formats by extension (images, exported meshes), known whether or not this build
// can write images.
#pragma once

#include <string>

namespace radiosity {

enum class ImageFormat { kNone, kExr, kPng };

// From the extension, any case: .exr, .png, else kNone.
ImageFormat image_format_of(const std::string& path);

inline bool is_image_path(const std::string& path) {
  return image_format_of(path) != ImageFormat::kNone;
}

enum class ExportFormat { kNone, kGlb, kPly };

// From the extension, any case: .glb, .ply, else kNone.
ExportFormat export_format_of(const std::string& path);

inline bool is_export_path(const std::string& path) {
  return export_format_of(path) != ExportFormat::kNone;
}

}  // namespace radiosity
