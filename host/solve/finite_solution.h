// Light that never leaves: B = E + rho K B has no finite solution in a closed scene whose every
// surface reflects all of a channel, and an iterative method would run to its cap (the direct
// one returned B = -1.5e15 for the closed box of rho = 1).
#pragma once

#include "scene/scene.h"
#include "solve/settings.h"
#include "visibility/bvh.h"

namespace radiosity {

// The closedness test follows this many photons from the emitters, each for this many bounces.
// A scene from which none of their 262,144 bounces escapes loses less than about 1e-5 of its
// light per bounce (its B would exceed 1e5 times E) or none.
constexpr int kClosednessPhotons = 1024;
constexpr int kClosednessBounces = 256;

// Throws InputError ("no finite solution") when, in some channel, every polygon's reflectance
// is 1 and light never leaves: photons from the emitters, reflected diffusely from polygon to
// polygon (leaving no closer than kMinElevation to its plane), always hit the front of one
// (nothing, or a polygon's back, would absorb them). The photons' paths are the same on every
// run. `bvh` null: one is built for the test.
void require_finite_solution(const Scene& scene, const SolveSettings& settings,
                             const PolygonBvh* bvh);

}  // namespace radiosity
