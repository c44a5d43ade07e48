// Light that never leaves: B = E + rho K B has no finite solution in a closed scene whose every
// surface reflects all of a channel, and an iterative method would run to its cap (the direct
// one returned B = -1.5e15 for the closed box of rho = 1).
#pragma once

#include "scene/scene.h"
#include "solve/settings.h"
#include "visibility/bvh.h"

namespace radiosity {

// The most elements the closedness test of require_finite_solution takes (their pairs are its
// cost); a larger lossless scene is left to the solve, which reports reaching its cap.
constexpr size_t kMaxClosednessElements = 4000;

// Throws InputError ("no finite solution") when, in some channel, every polygon's reflectance
// is 1 and the scene is closed: no light escapes, sum A (1 - kappa) within AMBIENT_MIN_ESCAPE
// of the area (or below zero), kappa an element's summed F V to every other, on one element
// per polygon, analytic F and the solve's visibility rays (`bvh` null: nothing occludes).
void require_finite_solution(const Scene& scene, const SolveSettings& settings,
                             const PolygonBvh* bvh);

}  // namespace radiosity
