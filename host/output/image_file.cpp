// Image files: EXR keeps linear radiance, PNG is exposed and tone-mapped to 8-bit sRGB.
#include "output/image_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "image_io/image_codec.h"
#include "output/image_format.h"
#include "output/tone_map.h"

namespace radiosity {

namespace {

double pixel_luminance(const float* rgb) { return luminance(glm::dvec3(rgb[0], rgb[1], rgb[2])); }

std::vector<std::uint8_t> tone_map(const Image& image, double scale) {
  std::vector<std::uint8_t> encoded(image.rgb.size());
  for (std::size_t i = 0; i < image.rgb.size(); ++i) {
    encoded[i] =
        static_cast<std::uint8_t>(std::lround(255.0 * srgb_encode(exposed(image.rgb[i], scale))));
  }
  return encoded;
}

}  // namespace

double image_exposure_scale(const Image& image, double exposure_stops) {
  std::vector<double> lit;
  for (std::size_t i = 0; i < image.rgb.size(); i += 3) {
    const double y = pixel_luminance(&image.rgb[i]);
    if (y > 0.0) lit.push_back(y);
  }
  double key = 0.0;
  if (!lit.empty()) {
    const auto rank = lit.begin() + static_cast<std::ptrdiff_t>(kKeyPercentile * (lit.size() - 1));
    std::nth_element(lit.begin(), rank, lit.end());
    key = *rank;
  }
  return exposure_scale(key, exposure_stops);
}

void write_image(const std::string& path, const Image& image, double exposure_stops) {
  OutputFile file(path);
  write_image_to(file, image, exposure_stops);
  commit_output(file);
}

void write_image_to(OutputFile& file, const Image& image, double exposure_stops) {
  write_exposed_image_to(file, image, image_exposure_scale(image, exposure_stops));
}

void write_exposed_image_to(OutputFile& file, const Image& image, double png_scale) {
  const std::string& path = file.path();
  const ImageFormat format = image_format_of(path);
  if (format == ImageFormat::kNone) {
    throw std::runtime_error(path + ": unknown image format (use .exr or .png)");
  }
  const std::size_t expected_values = 3 * static_cast<std::size_t>(std::max(image.width, 0)) *
                                      static_cast<std::size_t>(std::max(image.height, 0));
  if (image.width < 1 || image.height < 1 || image.rgb.size() != expected_values) {
    throw std::runtime_error(path + ": cannot write a " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + " image from " +
                             std::to_string(image.rgb.size()) + " values");
  }

  const bool png = format == ImageFormat::kPng;
  std::vector<std::uint8_t> encoded;
  if (png) encoded = tone_map(image, png_scale);
  std::vector<unsigned char> bytes;
  std::string why;
  if (!image_codec().encode(path, image.width, image.height,
                            png ? ImageCodec::Pixels::uint8 : ImageCodec::Pixels::float32,
                            png ? static_cast<const void*>(encoded.data())
                                : static_cast<const void*>(image.rgb.data()),
                            &bytes, &why)) {
    throw std::runtime_error(path + ": " + why);
  }
  file.write(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace radiosity
