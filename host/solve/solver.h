// Solving: mesh + scene + settings -> radiosity per element, by the chosen method and backend.
#pragma once

#include <memory>
#include <vector>

#include "cl/runtime.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "visibility/bvh.h"

namespace radiosity {

// `runtime` is the OpenCL device for Backend::opencl (unused by the CPU backend). Throws
// InputError when the problem cannot be solved as asked (too large for the memory, a method
// the backend lacks, too large for the direct method).
Solution solve(const Scene& scene, const Mesh& mesh, const SolveSettings& settings,
               ClRuntime* runtime = nullptr);

// Method::hierarchical: makes its own elements from the scene's polygons (the leaves of the
// refined quadtrees) and solves on them, on the CPU or (Backend::opencl) on `runtime`'s device.
HierarchicalResult solve_hierarchical(const Scene& scene, const SolveSettings& settings,
                                      ClRuntime* runtime = nullptr);

// The BVH for occlusion tests, or null (with the reason in `skipped`) when none is needed: no
// rays asked for, or no polygon can hide one from another.
std::unique_ptr<PolygonBvh> occlusion_bvh(const Scene& scene, const SolveSettings& settings,
                                          std::vector<SkippedEffect>& skipped);

}  // namespace radiosity
