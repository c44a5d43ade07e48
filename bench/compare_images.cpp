// compare_images: block-averaged relative error between a test EXR and a reference EXR.
#include <OpenImageIO/imageio.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "output/image_file.h"
#include "output/output_file.h"

namespace {

constexpr int kExitBadInput = 2;

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // 3 floats per pixel, row-major
};

// Reads the first three channels as float; a one-channel image is repeated into grey.
RgbImage read_rgb(const std::string& path) {
  auto input = OIIO::ImageInput::open(path);
  if (!input) throw std::runtime_error(path + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = input->spec();
  if (spec.nchannels != 1 && spec.nchannels < 3) {
    throw std::runtime_error(path + ": " + std::to_string(spec.nchannels) +
                             " channels; expected 1 (grey) or at least 3 (RGB)");
  }
  std::vector<float> pixels(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    throw std::runtime_error(path + ": " + input->geterror());
  }
  RgbImage image;
  image.width = spec.width;
  image.height = spec.height;
  const size_t count = static_cast<size_t>(spec.width) * spec.height;
  image.rgb.resize(3 * count);
  for (size_t i = 0; i < count; ++i) {
    for (int c = 0; c < 3; ++c) {
      image.rgb[3 * i + c] = pixels[i * spec.nchannels + (spec.nchannels == 1 ? 0 : c)];
    }
  }
  return image;
}

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
  double luminance() const { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }  // Rec. 709
  Rgb& operator+=(const Rgb& other) {
    r += other.r;
    g += other.g;
    b += other.b;
    return *this;
  }
};

// Mean colour of each block x block tile; tiles at the right and bottom edges may be partial.
std::vector<Rgb> block_means(const RgbImage& image, int block) {
  const int blocks_x = (image.width + block - 1) / block;
  const int blocks_y = (image.height + block - 1) / block;
  std::vector<Rgb> sums(static_cast<size_t>(blocks_x) * blocks_y);
  std::vector<int> counts(sums.size(), 0);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const size_t tile = static_cast<size_t>(y / block) * blocks_x + x / block;
      const float* pixel = &image.rgb[3 * (static_cast<size_t>(y) * image.width + x)];
      sums[tile] += Rgb{pixel[0], pixel[1], pixel[2]};
      ++counts[tile];
    }
  }
  for (size_t i = 0; i < sums.size(); ++i) {
    sums[i].r /= counts[i];
    sums[i].g /= counts[i];
    sums[i].b /= counts[i];
  }
  return sums;
}

// Linear interpolation between order statistics (numpy's default), q in [0, 1].
double quantile(const std::vector<double>& sorted, double q) {
  const double position = q * (sorted.size() - 1);
  const size_t below = static_cast<size_t>(position);
  const size_t above = std::min(below + 1, sorted.size() - 1);
  return sorted[below] + (position - below) * (sorted[above] - sorted[below]);
}

struct Comparison {
  int blocks_x = 0, blocks_y = 0;
  std::vector<double> tile_error;  // (A - B) / B per tile, row-major; NaN where B is not lit
  int blocks = 0;
  double mean_error = NAN, median_error = NAN, p90_error = NAN;
  Rgb ratio{NAN, NAN, NAN};  // per channel: mean of A over the compared blocks / mean of B
};

Comparison compare(const RgbImage& test, const RgbImage& reference, int block,
                   double lit_threshold) {
  const std::vector<Rgb> a = block_means(test, block);
  const std::vector<Rgb> b = block_means(reference, block);
  double reference_mean = 0.0;
  for (size_t i = 0; i < reference.rgb.size(); i += 3) {
    reference_mean += Rgb{reference.rgb[i], reference.rgb[i + 1], reference.rgb[i + 2]}.luminance();
  }
  reference_mean /= static_cast<double>(reference.rgb.size() / 3);

  Comparison result;
  result.blocks_x = (reference.width + block - 1) / block;
  result.blocks_y = (reference.height + block - 1) / block;
  result.tile_error.assign(b.size(), NAN);
  std::vector<double> errors;
  Rgb sum_a, sum_b;
  for (size_t i = 0; i < b.size(); ++i) {
    const double lb = b[i].luminance();
    // Dark blocks are left out: their relative error is noise over a near-zero denominator.
    // Written as a negation so that NaN blocks are left out too.
    if (!(lb > lit_threshold * reference_mean && lb > 0.0)) continue;
    result.tile_error[i] = (a[i].luminance() - lb) / lb;
    errors.push_back(std::abs(result.tile_error[i]));
    sum_a += a[i];
    sum_b += b[i];
  }
  result.blocks = static_cast<int>(errors.size());
  if (errors.empty()) return result;
  std::sort(errors.begin(), errors.end());
  double total = 0.0;
  for (double e : errors) total += e;
  result.mean_error = total / errors.size();
  result.median_error = quantile(errors, 0.5);
  result.p90_error = quantile(errors, 0.9);
  result.ratio = {sum_a.r / sum_b.r, sum_a.g / sum_b.g, sum_a.b / sum_b.b};
  return result;
}

// The error map: each pixel its tile's signed error, red where A is brighter than B and blue
// where darker, full at kErrorMapFullScale; tiles not compared are black.
constexpr double kErrorMapFullScale = 0.1;

radiosity::Image error_map(const Comparison& result, int width, int height, int block) {
  radiosity::Image image;
  image.width = width;
  image.height = height;
  image.rgb.assign(3 * static_cast<size_t>(width) * height, 0.0f);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double e = result.tile_error[static_cast<size_t>(y / block) * result.blocks_x + x / block];
      if (!std::isfinite(e)) continue;
      const float level = static_cast<float>(std::min(std::abs(e) / kErrorMapFullScale, 1.0));
      float* pixel = &image.rgb[3 * (static_cast<size_t>(y) * width + x)];
      pixel[e > 0.0 ? 0 : 2] = level;
      pixel[1] = 0.15f * level;
    }
  }
  return image;
}

// NaN (nothing compared, or a channel that is black in B) becomes null.
nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  std::string test_path, reference_path, json_path, map_path;
  int block = 8;
  double lit_threshold = 0.05;
  const CLI::Range kPositive(1, std::numeric_limits<int>::max());
  CLI::App app{"Compares image A against reference B over blocks of pixels (luminance)."};
  app.add_option("A", test_path, "image under test (EXR)")->required();
  app.add_option("B", reference_path, "reference image (EXR), same size")->required();
  app.add_option("--block", block, "block size in pixels")->capture_default_str()->check(kPositive);
  app.add_option("--lit-threshold", lit_threshold,
                 "compare blocks whose B luminance exceeds this times B's mean luminance")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--json", json_path, "also write the results as JSON");
  app.add_option("--error-map", map_path,
                 "also write each tile's signed error as an image (.png or .exr): red where A is "
                 "brighter, blue where darker, full at 10%; black where not compared");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  Comparison result;
  try {
    const RgbImage test = read_rgb(test_path);
    const RgbImage reference = read_rgb(reference_path);
    if (test.width != reference.width || test.height != reference.height) {
      throw std::runtime_error("sizes differ: " + test_path + " is " + std::to_string(test.width) +
                               "x" + std::to_string(test.height) + ", " + reference_path + " is " +
                               std::to_string(reference.width) + "x" +
                               std::to_string(reference.height));
    }
    result = compare(test, reference, block, lit_threshold);
    if (!map_path.empty()) {
      radiosity::OutputFile file(map_path);
      radiosity::write_exposed_image_to(file, error_map(result, test.width, test.height, block),
                                        1.0);
      radiosity::commit_output(file);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  }

  std::printf("A: %s\nB: %s (reference)\n", test_path.c_str(), reference_path.c_str());
  std::printf("blocks compared   %d (%dx%d px, lit threshold %g x mean)\n", result.blocks, block,
              block, lit_threshold);
  std::printf("relative error    mean %.4f  median %.4f  p90 %.4f\n", result.mean_error,
              result.median_error, result.p90_error);
  std::printf("ratio A/B         r %.4f  g %.4f  b %.4f\n", result.ratio.r, result.ratio.g,
              result.ratio.b);

  if (!json_path.empty()) {
    const nlohmann::json report = {{"a", test_path},
                                   {"b", reference_path},
                                   {"block", block},
                                   {"lit_threshold", lit_threshold},
                                   {"blocks", result.blocks},
                                   {"relative_error",
                                    {{"mean", number_or_null(result.mean_error)},
                                     {"median", number_or_null(result.median_error)},
                                     {"p90", number_or_null(result.p90_error)}}},
                                   {"channel_ratio",
                                    {number_or_null(result.ratio.r), number_or_null(result.ratio.g),
                                     number_or_null(result.ratio.b)}}};
    try {
      radiosity::OutputFile file(json_path);
      file.write(report.dump(2) + "\n");
      radiosity::commit_output(file);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return kExitBadInput;
    }
  }
  return 0;
}
