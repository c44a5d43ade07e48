// Image files: EXR keeps linear radiance, PNG is exposed and tone-mapped to 8-bit sRGB.
#include "output/image_file.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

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

  std::vector<std::uint8_t> encoded;
  if (format == ImageFormat::kPng) encoded = tone_map(image, png_scale);
  const OIIO::TypeDesc type =
      format == ImageFormat::kPng ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
  const void* pixels = format == ImageFormat::kPng ? static_cast<const void*>(encoded.data())
                                                   : static_cast<const void*>(image.rgb.data());

  // The writer is chosen by the output's extension, and writes into memory (OpenImageIO's
  // PNG and OpenEXR writers both take an IOProxy), never to a path of its own choosing.
  const auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error(path + ": cannot write: " + OIIO::geterror());
  OIIO::Filesystem::IOVecOutput encoded_file;
  const OIIO::ImageSpec spec(image.width, image.height, 3, type);
  const bool written = out->supports("ioproxy") && out->set_ioproxy(&encoded_file) &&
                       out->open(path, spec) && out->write_image(type, pixels) && out->close() &&
                       !out->has_error() && encoded_file.error().empty();
  if (!written) {
    const std::string reason = out->has_error() ? out->geterror() : encoded_file.error();
    throw std::runtime_error(path + ": cannot encode the image: " +
                             (reason.empty() ? "the writer takes no IOProxy" : reason));
  }
  const std::vector<unsigned char>& bytes = encoded_file.buffer();
  file.write(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace radiosity
