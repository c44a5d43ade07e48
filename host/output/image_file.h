// Image files: EXR keeps linear radiance, PNG is exposed and tone-mapped to 8-bit sRGB.
#pragma once

#include <string>

#include "output/atomic_file.h"
#include "output/image_format.h"
#include "output/render.h"

namespace radiosity {

// Writes atomically (a temporary file renamed into place): on failure no file is left behind.
// PNG: radiance times 2^exposure_stops times an automatic key (the lit pixels' 95th percentile
// luminance maps to 0.9), then clipped and sRGB-encoded. Throws std::runtime_error on failure.
void write_image(const std::string& path, const Image& image, double exposure_stops = 0.0);

// The same into `file`'s temporary, left for the caller to commit with its other outputs.
void write_image_to(AtomicFile& file, const Image& image, double exposure_stops = 0.0);

}  // namespace radiosity
