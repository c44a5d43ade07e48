// The tone map of every 8-bit output (PNG images, exported vertex colours): linear radiance
// times an exposure scale, clipped to [0, 1], then sRGB-encoded where the format wants it.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

namespace radiosity {

// The automatic exposure maps this percentile of the lit radiance's luminance to kKeyValue: a
// few bright emitters may clip, the lit surfaces keep their range.
constexpr double kKeyPercentile = 0.95;
constexpr double kKeyValue = 0.9;

double luminance(const glm::dvec3& rgb);

// kKeyValue / key (1 when the key is not positive) times 2^exposure_stops.
double exposure_scale(double key_luminance, double exposure_stops);

// The kKeyPercentile luminance of the lit elements, by area: what the automatic exposure of an
// exported mesh keys on, as a picture's keys on its lit pixels. 0 when nothing is lit.
double area_key_luminance(const std::vector<glm::dvec3>& radiance, const std::vector<double>& area);

// scale * linear, clipped to [0, 1] (NaN to 0).
double exposed(double linear, double scale);
double srgb_encode(double linear);

}  // namespace radiosity
