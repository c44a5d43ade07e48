// The image module: ImageCodec through OpenImageIO, built as libradiosity_image_io.so.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <exception>

#include "image_io/image_codec.h"

namespace radiosity {

namespace {

double linear_of_srgb(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

class OiioCodec final : public ImageCodec {
 public:
  bool encode(const std::string& path, int width, int height, Pixels type, const void* pixels,
              std::vector<unsigned char>* bytes, std::string* why) const override {
    try {
      return encode_unguarded(path, width, height, type, pixels, bytes, why);
    } catch (const std::exception& e) {
      *why = e.what();
      return false;
    }
  }

  bool mean_colour(const std::string& path, long long max_pixels, double rgb[3],
                   std::string* why) const override {
    try {
      return mean_unguarded(path, max_pixels, rgb, why);
    } catch (const std::exception& e) {
      *why = e.what();
      return false;
    }
  }

 private:
  // The writer is chosen by the extension and writes into memory (OpenImageIO's PNG and
  // OpenEXR writers both take an IOProxy), never to a path of its own choosing.
  static bool encode_unguarded(const std::string& path, int width, int height, Pixels type,
                               const void* pixels, std::vector<unsigned char>* bytes,
                               std::string* why) {
    const OIIO::TypeDesc format =
        type == Pixels::uint8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
    const auto out = OIIO::ImageOutput::create(path);
    if (!out) {
      *why = "cannot write: " + OIIO::geterror();
      return false;
    }
    OIIO::Filesystem::IOVecOutput encoded;
    const OIIO::ImageSpec spec(width, height, 3, format);
    const bool written = out->supports("ioproxy") && out->set_ioproxy(&encoded) &&
                         out->open(path, spec) && out->write_image(format, pixels) &&
                         out->close() && !out->has_error() && encoded.error().empty();
    if (!written) {
      const std::string reason = out->has_error() ? out->geterror() : encoded.error();
      *why = "cannot encode the image: " +
             (reason.empty() ? std::string("the writer takes no IOProxy") : reason);
      return false;
    }
    *bytes = encoded.buffer();
    return true;
  }

  static bool mean_unguarded(const std::string& path, long long max_pixels, double rgb[3],
                             std::string* why) {
    auto input = OIIO::ImageInput::open(path);
    if (!input) {
      *why = OIIO::geterror();
      return false;
    }
    const OIIO::ImageSpec& spec = input->spec();
    const long long pixels = static_cast<long long>(spec.width) * spec.height * spec.depth;
    if (pixels <= 0 || pixels > max_pixels || spec.nchannels < 1) {
      *why = "an image of " + std::to_string(pixels) + " pixels (at most " +
             std::to_string(max_pixels) + " are averaged)";
      return false;
    }
    const bool encoded = spec.format.basetype == OIIO::TypeDesc::UINT8 ||
                         spec.format.basetype == OIIO::TypeDesc::UINT16;
    const int channels = spec.nchannels >= 3 ? 3 : 1;
    constexpr int kRowsAtOnce = 64;
    std::vector<float> rows(static_cast<size_t>(spec.width) * kRowsAtOnce * channels);
    double sum[3] = {0.0, 0.0, 0.0};
    for (int z = 0; z < spec.depth; ++z) {
      for (int y = spec.y; y < spec.y + spec.height; y += kRowsAtOnce) {
        const int end = std::min(y + kRowsAtOnce, spec.y + spec.height);
        if (!input->read_scanlines(0, 0, y, end, spec.z + z, 0, channels, OIIO::TypeDesc::FLOAT,
                                   rows.data())) {
          *why = input->geterror();
          return false;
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
    for (int c = 0; c < 3; ++c) rgb[c] = sum[c] / double(pixels);
    return true;
  }
};

}  // namespace

}  // namespace radiosity

extern "C" const radiosity::ImageCodec* radiosity_image_codec_v1() {
  static const radiosity::OiioCodec codec;
  return &codec;
}
