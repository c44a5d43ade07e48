// Validation of scene data: polygons must be planar, convex and non-degenerate; materials physical.
#pragma once

#include <string>

#include "scene/scene.h"

namespace radiosity {

// A vertex may leave the polygon's plane by this fraction of the polygon's diameter (measured
// data such as the Cornell box's left wall is warped by about 0.1%).
constexpr double kPlanarityTolerance = 1e-2;
// Polygons whose area is below this fraction of their squared diameter are degenerate.
constexpr double kDegenerateAreaFraction = 1e-12;

// Throws InputError at `where` (file:line) when the polygon cannot be meshed.
void validate_polygon(const Polygon& polygon, const std::string& where);

// Throws InputError when reflectance leaves [0, 1] (at reflectance_where, the Kd line) or
// emission is negative (at emission_where, the Ke line).
void validate_material(const Material& material, const std::string& reflectance_where,
                       const std::string& emission_where);

}  // namespace radiosity
