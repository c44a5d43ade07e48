// ImageCodec: the image files the program reads and writes, through OpenImageIO in a module of
// its own (libradiosity_image_io.so) that is loaded at first use. Linking OpenImageIO and the
// libraries it brings (Debian 12: about 250 of them) costs every process about 0.4 s of dynamic
// linking before main; a run that writes no image and reads no texture now never pays it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace radiosity {

class ImageCodec {
 public:
  enum class Pixels { uint8, float32 };

  virtual ~ImageCodec() = default;
  // Encodes width x height RGB pixels (row-major, top row first) in the format that `path`'s
  // extension names, into `bytes`. False with the reason in `why` when the encoder refuses.
  virtual bool encode(const std::string& path, int width, int height, Pixels type,
                      const void* pixels, std::vector<unsigned char>* bytes,
                      std::string* why) const = 0;
  // The mean linear RGB of the image at `path` (8- and 16-bit images decoded from sRGB, half and
  // float taken as linear; grey images grey; texels clamped to [0, 1], NaN as 0). False with the
  // reason in `why` when it cannot be read or has more than `max_pixels` pixels.
  virtual bool mean_colour(const std::string& path, long long max_pixels, double rgb[3],
                           std::string* why) const = 0;
};

// The module's file, in place of the one beside the installed program or in the build folder.
constexpr const char* kImageModuleVariable = "RADIOSITY_IMAGE_MODULE";

// The codec of the module, loaded on the first call. Throws std::runtime_error naming the module
// and the loader's reason when it cannot be loaded.
const ImageCodec& image_codec();

// The seconds the first call of image_codec() spent loading the module; 0 before that.
double image_codec_load_seconds();

}  // namespace radiosity

// The module's one entry point, looked up by name. The number is ImageCodec's version, raised
// with every change of it, so that a module of another version is refused instead of called.
extern "C" const radiosity::ImageCodec* radiosity_image_codec_v1();
