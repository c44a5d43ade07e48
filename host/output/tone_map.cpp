// The tone map of every 8-bit output: exposure, clipping, sRGB.
#include "output/tone_map.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>

namespace radiosity {

double luminance(const glm::dvec3& rgb) { return 0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z; }

double exposure_scale(double key_luminance, double exposure_stops) {
  const double key = key_luminance > 0.0 ? kKeyValue / key_luminance : 1.0;
  return key * std::exp2(exposure_stops);
}

double area_key_luminance(const std::vector<glm::dvec3>& radiance,
                          const std::vector<double>& area) {
  std::vector<std::size_t> lit;
  double lit_area = 0.0;
  for (std::size_t i = 0; i < radiance.size(); ++i) {
    if (luminance(radiance[i]) > 0.0 && area[i] > 0.0) {
      lit.push_back(i);
      lit_area += area[i];
    }
  }
  if (lit.empty()) return 0.0;
  std::sort(lit.begin(), lit.end(), [&](std::size_t a, std::size_t b) {
    return luminance(radiance[a]) < luminance(radiance[b]);
  });
  double below = 0.0;
  for (std::size_t i : lit) {
    below += area[i];
    if (below >= kKeyPercentile * lit_area) return luminance(radiance[i]);
  }
  return luminance(radiance[lit.back()]);
}

double exposed(double linear, double scale) {
  // max(0, x) first: it also turns NaN into 0.
  return std::min(std::max(0.0, scale * linear), 1.0);
}

double srgb_encode(double linear) {
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

}  // namespace radiosity
