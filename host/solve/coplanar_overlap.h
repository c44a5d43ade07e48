// Coplanar overlapping input polygons (a duplicated floor, a decal on a wall): each is lit and
// reflects as if the other were not there, so their light counts twice (the Cornell box with
// its floor twice: 17% more power). Input to warn about, not to refuse: z-fighting
// decals are common in exported models.
#pragma once

#include <optional>
#include <string>

#include "scene/scene.h"

namespace radiosity {

// Polygons lie in one plane when every corner of one is within this fraction of the larger's
// side (square root of its area) of the other's plane, and their normals within it of parallel.
constexpr double kCoplanarTolerance = 1e-5;
// They overlap when the area they share exceeds this fraction of the smaller one's.
constexpr double kOverlapAreaFraction = 1e-6;

struct CoplanarOverlaps {
  long long pairs = 0;
  int first = -1, second = -1;  // the first pair found (polygon indices, first < second)
};

// Pairs of polygons in one plane, facing the same way, that share a positive area; the
// candidates come from a BVH over the polygons' bounds, so the cost grows with the pairs that
// touch, not with the square of the polygons.
CoplanarOverlaps find_coplanar_overlaps(const Scene& scene);

// One warning line for the pairs found (their count and the first pair), or none.
std::optional<std::string> coplanar_overlap_warning(const Scene& scene);

}  // namespace radiosity
