// Image files: EXR keeps linear radiance, PNG is exposed and tone-mapped to 8-bit sRGB.
#pragma once

#include <string>

#include "output/image_format.h"
#include "output/output_file.h"
#include "output/render.h"

namespace radiosity {

// Writes atomically (output/output_file.h): on failure the old file, if any, is left as it was.
// PNG: radiance times 2^exposure_stops times an automatic key (the lit pixels' 95th percentile
// luminance maps to 0.9), then clipped and sRGB-encoded. Throws std::runtime_error on failure.
void write_image(const std::string& path, const Image& image, double exposure_stops = 0.0);

// The same into `file`, left for the caller to commit with its other outputs. The image is
// encoded in memory, so that every error of the encoder and of the file is seen.
void write_image_to(OutputFile& file, const Image& image, double exposure_stops = 0.0);

// The PNG scale of write_image_to: the automatic key times 2^exposure_stops.
double image_exposure_scale(const Image& image, double exposure_stops);
// The same with the PNG's scale given, so that a series of pictures shares one exposure.
void write_exposed_image_to(OutputFile& file, const Image& image, double png_scale);

}  // namespace radiosity
